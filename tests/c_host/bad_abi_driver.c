/* A driver that speaks another ABI version: the host must refuse it with a message. */
#include <string.h>

#include <unscatter/driver_abi.h>

static const char* bad_name(void) {
  return "bad-abi";
}

UNSCATTER_DRIVER_EXPORT const unscatter_driver_v1* unscatter_driver_entry(
    uint32_t host_abi_version) {
  static unscatter_driver_v1 table;
  (void)host_abi_version;
  memset(&table, 0, sizeof table);
  table.abi_version = UNSCATTER_DRIVER_ABI_VERSION + 41u;
  table.struct_size = sizeof table;
  table.name = bad_name;
  return &table;
}
