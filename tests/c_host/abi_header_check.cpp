// The ABI header must compile as C++ without warnings (built with -Werror).
#include <unscatter/driver_abi.h>

static_assert(UNSCATTER_DRIVER_ABI_VERSION >= 1u, "ABI version");
int main() {
  return sizeof(unscatter_driver_v1) > 0 ? 0 : 1;
}
