#include "driver/profiles_command.h"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <vector>

#include "driver/driver_loader.h"
#include "formats/profile_json.h"

namespace unscatter {
namespace {

int list_profiles_command() {
  const auto dirs = default_profile_dirs();
  const auto listing = list_profiles(dirs);
  if (listing.empty()) {
    std::printf("no profiles found\n");
    return 1;
  }
  for (const auto& p : listing)
    std::printf("%-16s %-40s %s%s\n", p.id.c_str(), p.name.c_str(), p.path.string().c_str(),
                !p.error.empty() ? ("  (invalid: " + p.error + ")").c_str()
                : p.printable    ? ""
                                 : "  (base: not printable)");
  return 0;
}

int show_profile_command(const std::string& name) {
  const auto dirs = default_profile_dirs();
  std::fputs(describe_resolved_profile(resolve_profile(find_profile(name, dirs), dirs)).c_str(),
             stdout);
  return 0;
}

int validate_profile_command(const std::string& file) {
  const ProfileCheck check = validate_profile(file, default_profile_dirs());
  if (!check.ok) {
    std::fprintf(stderr, "unscatter: error: %s\n", check.message.c_str());
    return 1;
  }
  if (check.printable)
    std::printf("%s: ok, printable\n", file.c_str());
  else
    std::printf("ok: %s\n", check.message.c_str());
  return 0;
}

}  // namespace

CLI::App* add_drivers_command(CLI::App& app, HostOptions& host) {
  CLI::App* drivers = app.add_subcommand("drivers", "List the print drivers found");
  drivers->add_option("--driver-path", host.driver_paths, "Extra folder to search for drivers");
  return drivers;
}

CLI::App* add_formats_command(CLI::App& app, HostOptions& host) {
  CLI::App* formats = app.add_subcommand("formats", "List the output formats of the driver");
  formats->add_option("--driver", host.driver, "Driver to ask (default j750)");
  formats->add_option("--driver-path", host.driver_paths, "Extra folder to search for drivers");
  return formats;
}

CLI::App* add_profiles_command(CLI::App& app, ProfilesArgs& args) {
  CLI::App* profiles = app.add_subcommand("profiles", "List, show or validate printer profiles");
  CLI::App* show =
      profiles->add_subcommand("show", "Print a resolved profile and where each value came from");
  show->add_option("name", args.show_name, "Profile name or JSON path")->required();
  CLI::App* validate = profiles->add_subcommand("validate", "Check a profile file");
  validate->add_option("file", args.validate_file, "Profile JSON file")->required();
  return profiles;
}

int run_drivers(const HostOptions& host) {
  std::vector<std::filesystem::path> extra(host.driver_paths.begin(), host.driver_paths.end());
  std::vector<std::string> problems;
  const auto folders = driver_search_path(extra);
  auto drivers = discover_drivers(folders, &problems);
  for (const auto& p : problems) std::fprintf(stderr, "warning: %s\n", p.c_str());
  for (const auto& d : drivers)
    std::printf("%-10s %-8s %s\n           %s\n", d->name().c_str(), d->table().version(),
                d->table().description(), d->path().string().c_str());
  if (drivers.empty()) {
    std::string searched;
    for (const auto& f : folders) searched += " " + f.string();
    std::fprintf(stderr, "unscatter: no drivers found in:%s\n", searched.c_str());
    return 1;
  }
  return 0;
}

int run_formats(const HostOptions& host) {
  const unscatter_driver_v1& driver = pick_driver(host);
  for (size_t i = 0; i < driver.format_count(); ++i) {
    const char *id = nullptr, *extension = nullptr, *description = nullptr;
    driver.format_info(i, &id, &extension, &description);
    std::printf("%-12s .%-6s %s\n", id, extension, description);
  }
  return 0;
}

int run_profiles(const ProfilesArgs& args, const CLI::App& profiles) {
  if (profiles.got_subcommand("show")) return show_profile_command(args.show_name);
  if (profiles.got_subcommand("validate")) return validate_profile_command(args.validate_file);
  return list_profiles_command();
}

}  // namespace unscatter
