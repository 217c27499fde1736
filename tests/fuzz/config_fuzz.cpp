// SPDX-License-Identifier: AGPL-3.0-or-later
// libFuzzer target: a --config file through the bake's own command line (the checks of
// apps/probebake/cli_util.h, CLI11's TOML reader, the bake's options and their checks), as
// `probebake scene.gltf -o out.bin --config FILE` reads it. Built by scripts/fuzz.sh.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "bake_options.h"
#include "cli_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string path = "/tmp/probebake_config_fuzz." + std::to_string(getpid()) + ".toml";
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return 0;
  std::fwrite(data, 1, size, f);
  std::fclose(f);
  std::vector<std::string> args = {"probebake", "scene.gltf", "-o", "out.bin", "--config", path};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  CLI::App app{"", "probebake"};
  probebake::BakeCommandLine cl;
  probebake::addBakeOptions(app, &cl);
  if (probebake::parseCommandLine(app, int(argv.size()), argv.data(), "")) return 0;
  std::string error;
  (void)probebake::finishBakeOptions(&cl, &error);
  return 0;
}
