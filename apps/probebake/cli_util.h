// SPDX-License-Identifier: AGPL-3.0-or-later
// Small parsing helpers shared by the verbs.
#pragma once

#include <CLI/CLI.hpp>

#include <sys/stat.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "core/atomic_file.h"
#include "core/progress.h"
#include "exit_codes.h"

namespace probebake {

// "x,y,z" -> three floats; false on anything else.
inline bool parseTriple(const std::string& text, float out[3]) {
  std::istringstream in(text);
  char c1 = 0, c2 = 0;
  if (!(in >> out[0] >> c1 >> out[1] >> c2 >> out[2]) || c1 != ',' || c2 != ',') return false;
  in >> std::ws;
  return in.eof();
}

inline int usageError(const std::string& verb, const std::string& message) {
  printError(message + " (see probebake" + (verb.empty() ? "" : " " + verb) + " --help)");
  return kExitUsage;
}

// What the TOML subset --config takes (CLI11's: key = value lines, [section] headers, #
// comments) would refuse in `text` with a message naming something else: a UTF-8 byte-order
// mark (read as part of the first key), a multi-line string (''' or """: its pieces became
// several values), a key given twice (two values for one option). "line N: ..." or "".
inline std::string configTextProblem(const std::string& text) {
  if (text.rfind("\xEF\xBB\xBF", 0) == 0)
    return "line 1: the file starts with a UTF-8 byte-order mark; save it without one";
  std::istringstream in(text);
  std::map<std::string, int> keys;  // section.key: its first line (a 1 MiB file holds ~10^5)
  std::string section, line;
  for (int n = 1; std::getline(in, line); ++n) {
    const size_t start = line.find_first_not_of(" \t");
    if (start == std::string::npos || line[start] == '#') continue;
    if (line.find("'''") != std::string::npos || line.find("\"\"\"") != std::string::npos)
      return "line " + std::to_string(n) + ": multi-line strings (''' or \"\"\") are not supported";
    if (line[start] == '[') {
      const size_t end = line.find(']', start);
      section = end == std::string::npos ? "" : line.substr(start + 1, end - start - 1) + ".";
      continue;
    }
    const size_t eq = line.find('=', start);
    if (eq == std::string::npos) continue;  // the parser names what it cannot read
    std::string key = line.substr(start, eq - start);
    key.erase(key.find_last_not_of(" \t") + 1);
    key = section + key;
    if (const auto [at, first] = keys.emplace(key, n); !first)
      return "line " + std::to_string(n) + ": key '" + key + "' is given twice (first on line " +
             std::to_string(at->second) + ")";
  }
  return "";
}

// A --config file is read as the other inputs are: a regular file (a FIFO would block, a
// device never end) of at most 1 MiB, or one error line and exit 74 before the parser reads it;
// then a text the parser would misread (configTextProblem) is one error line and exit 64.
inline constexpr off_t kMaxConfigBytes = off_t(1) << 20;
inline std::optional<int> checkConfigFile(const CLI::App& app, int argc, char** argv) {
  if (!app.get_option_no_throw("--config")) return std::nullopt;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    std::string path;
    if (a == "--config" && i + 1 < argc)
      path = argv[i + 1];
    else if (a.rfind("--config=", 0) == 0)
      path = a.substr(9);
    else
      continue;
    struct stat st {};
    std::string problem;
    if (::stat(path.c_str(), &st) != 0)
      problem = std::string("cannot open the config file: ") + std::strerror(errno);
    else if (!S_ISREG(st.st_mode))
      problem = "the config file is not a regular file";
    else if (st.st_size > kMaxConfigBytes)
      problem = "the config file is larger than 1 MiB";
    std::string text;
    if (problem.empty()) {
      if (FILE* f = std::fopen(path.c_str(), "rb")) {
        char buffer[4096];
        for (size_t got; text.size() <= size_t(kMaxConfigBytes) && (got = std::fread(buffer, 1, sizeof buffer, f)) > 0;)
          text.append(buffer, got);
        if (std::ferror(f)) problem = std::string("cannot read the config file: ") + std::strerror(errno);
        std::fclose(f);
      } else {
        problem = std::string("cannot read the config file: ") + std::strerror(errno);
      }
    }
    if (!problem.empty()) {
      printError(path + ": " + problem);
      return kExitIo;
    }
    if (const std::string bad = configTextProblem(text); !bad.empty()) {
      printError(path + ": " + bad);
      return kExitUsage;
    }
  }
  return std::nullopt;
}

// A parser's message as one line: control bytes as \xNN, at most 300 bytes (CLI11 echoes what
// it could not read, a 10 MB config key or raw binary included).
inline std::string clippedForLine(const std::string& text) {
  std::string out;
  for (const unsigned char c : text) {
    if (out.size() >= 300) return out + "...";
    if (c < 0x20 || c == 0x7F) {
      char hex[8];
      std::snprintf(hex, sizeof hex, "\\x%02X", c);
      out += hex;
    } else {
      out += char(c);
    }
  }
  return out;
}

// Parses the command line of `verb` ("" for the bake). Returns the exit code when the program
// should stop here: 0 after --help or --version, 64 (one error line) on a bad command line,
// 74 for a config file that cannot be read (checkConfigFile).
inline std::optional<int> parseCommandLine(CLI::App& app, int argc, char** argv,
                                           const std::string& verb) {
  if (const auto stop = checkConfigFile(app, argc, argv)) return stop;
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    return usageError(verb, clippedForLine(e.what()));
  }
  // No option takes an empty value: `--checkpoint "$DIR"` with DIR unset would otherwise be no
  // checkpoint at all, silently.
  for (const CLI::Option* o : app.get_options())
    if (o->get_type_size() != 0 && o->count() > 0)
      for (const std::string& v : o->results())
        if (v.empty())
          return usageError(verb, (o->get_name().empty() ? "an argument" : o->get_name()) +
                                      ": an empty value (an unset variable?)");
  return std::nullopt;
}

// The files a verb writes (empty and "-" skipped), checked before any work: none may replace
// one of `inputs` or another output, or something that is not a regular file (a FIFO, a
// device), and each one's folder must exist (but `made_dir`, which the verb creates). Returns
// the exit code after one error line.
inline std::optional<int> checkVerbOutputs(const std::string& verb, const std::vector<std::string>& outputs,
                                           const std::vector<std::string>& inputs,
                                           const std::string& made_dir = "") {
  const Status s = checkOutputFiles(outputs, inputs, made_dir);
  if (s.isOk()) return std::nullopt;
  if (s.code() == ErrorCode::kUsage) return usageError(verb, s.message());
  printError(s.message());
  return exitCodeFor(s.code());
}

// Writes `text` atomically to `path`, or to stdout when `path` is "-".
inline Status writeOrPrint(const std::string& path, const std::string& text) {
  return path == kStdout ? writeToStdout(text.data(), text.size())
                         : writeFileAtomically(path, text);
}

}  // namespace probebake
