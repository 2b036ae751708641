#include "services/common/program_flags.h"

#include <algorithm>
#include <cstring>

#include "absl/container/flat_hash_map.h"
#include "absl/flags/commandlineflag.h"
#include "absl/flags/reflection.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "services/common/radish_version.h"

namespace radish {
namespace {

// argv[i] for i in [1, the first bare "--").
template <typename Fn>
void ForEachFlagArgument(int argc, char** argv, Fn fn) {
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--") == 0) return;
    fn(argv[i]);
  }
}

// The flag's name part: "--max-k=5" -> "max-k", "-h" -> "h".
absl::string_view FlagName(const char* argument) {
  absl::string_view a(argument);
  if (!absl::ConsumePrefix(&a, "--")) absl::ConsumePrefix(&a, "-");
  return a.substr(0, a.find('='));
}

// --help, -h, --helpfull or --helpshort (a value after '=' ignored).
bool IsHelpArgument(const char* argument) {
  if (argument[0] != '-') return false;
  const absl::string_view name = FlagName(argument);
  return name == "help" || name == "h" || name == "helpfull" ||
         name == "helpshort";
}

// Help text wrapped to 72 columns, each line indented by six spaces.
std::string Wrapped(absl::string_view text) {
  std::string out;
  std::string line;
  for (absl::string_view word : absl::StrSplit(text, ' ', absl::SkipEmpty())) {
    if (!line.empty() && line.size() + 1 + word.size() > 72) {
      absl::StrAppend(&out, "      ", line, "\n");
      line.clear();
    }
    absl::StrAppend(&line, line.empty() ? "" : " ", word);
  }
  if (!line.empty()) absl::StrAppend(&out, "      ", line, "\n");
  return out;
}

}  // namespace

std::string VersionLine(absl::string_view program) {
  const absl::string_view describe = RADISH_GIT_DESCRIBE;
  return absl::StrCat(program, " ", RADISH_VERSION, " (",
                      describe.empty() ? "" : absl::StrCat(describe, ", "),
                      RADISH_BUILD_TYPE, " build)");
}

void AcceptDashedFlagNames(int argc, char** argv) {
  ForEachFlagArgument(argc, argv, [](char* a) {
    if (a[0] != '-' || a[1] != '-') return;
    for (char* c = a + 2; *c != '\0' && *c != '='; ++c) {
      if (*c == '-') *c = '_';
    }
  });
}

bool AsksForVersion(int argc, char** argv) {
  bool asks = false;
  ForEachFlagArgument(argc, argv, [&asks](const char* a) {
    if (a[0] == '-' && FlagName(a) == "version") asks = true;
  });
  return asks;
}

bool AsksForHelp(int argc, char** argv) {
  bool asks = false;
  ForEachFlagArgument(argc, argv, [&asks](const char* a) {
    if (IsHelpArgument(a)) asks = true;
  });
  return asks;
}

std::vector<char*> WithoutHelpArguments(int argc, char** argv) {
  std::vector<char*> kept(argv, argv + std::min(argc, 1));
  bool positional_only = false;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--") == 0) positional_only = true;
    if (!positional_only && IsHelpArgument(argv[i])) continue;
    kept.push_back(argv[i]);
  }
  return kept;
}

std::vector<std::string> JoinRepeatedListFlags(int argc, char** argv) {
  std::vector<std::string> out;
  if (argc > 0) out.push_back(argv[0]);
  absl::flat_hash_map<std::string, size_t> first_use;  // name -> index in out
  bool positional_only = false;
  for (int i = 1; i < argc; ++i) {
    const absl::string_view a(argv[i]);
    if (a == "--") positional_only = true;
    const bool flag_like = !positional_only && a.size() > 2 && a[0] == '-';
    if (!flag_like) {
      out.emplace_back(a);
      continue;
    }
    absl::string_view name = a.substr(a[1] == '-' ? 2 : 1);
    std::optional<std::string> value;
    if (const size_t eq = name.find('='); eq != absl::string_view::npos) {
      value = std::string(name.substr(eq + 1));
      name = name.substr(0, eq);
    }
    absl::CommandLineFlag* flag = absl::FindCommandLineFlag(name);
    if (flag == nullptr || !flag->IsOfType<std::vector<std::string>>()) {
      out.emplace_back(a);
      continue;
    }
    if (!value) {
      if (i + 1 >= argc) {  // no value: absl's error, unchanged
        out.emplace_back(a);
        continue;
      }
      value = argv[++i];
    }
    auto [it, first] = first_use.try_emplace(std::string(name), out.size());
    if (first) {
      out.push_back(absl::StrCat("--", name, "=", *value));
    } else if (!value->empty()) {
      std::string& joined = out[it->second];
      if (joined.back() != '=') joined += ',';
      joined += *value;
    }
  }
  return out;
}

std::vector<char*> ArgvOf(std::vector<std::string>& args) {
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  return argv;
}

absl::Status CheckFlagArguments(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const absl::string_view a(argv[i]);
    if (a == "--") break;
    if (a.size() < 2 || a[0] != '-' || a == "-") continue;  // positional
    absl::string_view name = a.substr(a[1] == '-' ? 2 : 1);
    std::optional<absl::string_view> value;
    if (const size_t eq = name.find('='); eq != absl::string_view::npos) {
      value = name.substr(eq + 1);
      name = name.substr(0, eq);
    }
    absl::CommandLineFlag* flag = absl::FindCommandLineFlag(name);
    if (flag == nullptr && absl::StartsWith(name, "no") && !value) {
      flag = absl::FindCommandLineFlag(name.substr(2));  // --noforce
      if (flag != nullptr && flag->IsOfType<bool>()) continue;
      flag = nullptr;
    }
    if (flag == nullptr) {
      return absl::InvalidArgumentError(absl::StrCat("unknown flag --", name));
    }
    if (!value) {
      if (flag->IsOfType<bool>()) continue;
      if (i + 1 >= argc) {
        return absl::InvalidArgumentError(
            absl::StrCat("flag --", name, " needs a value"));
      }
      value = argv[++i];
    }
    std::string error;
    if (!flag->ParseFrom(*value, &error)) {
      return absl::InvalidArgumentError(
          absl::StrCat("bad value \"", *value, "\" for --", name, ": ", error));
    }
  }
  return absl::OkStatus();
}

std::vector<std::string> FlagsDefinedUnder(
    const std::vector<std::string>& dirs) {
  std::vector<std::string> names;
  for (const auto& [name, flag] : absl::GetAllFlags()) {
    const std::string file = flag->Filename();
    for (const std::string& dir : dirs) {
      if (absl::StartsWith(file, dir) ||
          absl::StrContains(file, absl::StrCat("/", dir))) {
        names.emplace_back(name);
        break;
      }
    }
  }
  std::sort(names.begin(), names.end());
  return names;
}

std::string DescribeFlags(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& name : names) {
    const absl::CommandLineFlag* flag = absl::FindCommandLineFlag(name);
    if (flag == nullptr) continue;
    const std::string value = flag->DefaultValue();
    absl::StrAppend(&out, "  --", name,
                    value.empty() ? "" : absl::StrCat("=", value), "\n",
                    Wrapped(flag->Help()));
  }
  return out;
}

std::optional<int> HandleServerHelpAndVersion(int argc, char** argv,
                                              absl::string_view program,
                                              absl::string_view usage,
                                              std::ostream& out) {
  if (AsksForVersion(argc, argv)) {
    out << VersionLine(program) << "\n";
    return 0;
  }
  if (!AsksForHelp(argc, argv)) return std::nullopt;
  out << usage << "\n\nFlags (--flag_name and --flag-name are the same):\n"
      << DescribeFlags(FlagsDefinedUnder({"services/"})) << "\n"
      << VersionLine(program) << "\n";
  return 0;
}

}  // namespace radish
