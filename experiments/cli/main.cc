// g2p: the command-line program. Global options, subcommand dispatch and usage errors.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/io/termination.h"
#include "core/parallel/parallel.h"
#include "core/util/check.h"
#include "experiments/cli/command.h"
#include "experiments/cli/version.h"

namespace g2p::cli {
namespace {

// std::filesystem's message without its prefix and the bracketed paths: "cannot create
// directories: Not a directory".
std::string FilesystemWhat(const std::filesystem::filesystem_error& e) {
  std::string what = e.what();
  const std::string prefix = "filesystem error: ";
  if (what.rfind(prefix, 0) == 0) what = what.substr(prefix.size());
  const size_t bracket = what.find(" [");
  return bracket == std::string::npos ? what : what.substr(0, bracket);
}

// nlohmann's message without its "[json.exception.type_error.305] " tag.
std::string JsonWhat(const nlohmann::json::exception& e) {
  const std::string what = e.what();
  const size_t tag = what.find("] ");
  return what.rfind("[json.exception.", 0) == 0 && tag != std::string::npos ? what.substr(tag + 2) : what;
}

std::vector<std::string> CommandNames() {
  std::vector<std::string> names = Commands().Names();
  std::sort(names.begin(), names.end());
  return names;
}

void PrintUsage(std::ostream& os) {
  os << "g2p " << Version() << ": gameplay to robot-policy priors (game2policy)\n\n"
     << "usage: g2p [--threads N] COMMAND [options]\n       g2p COMMAND --help\n       g2p --version\n\n"
     << "commands:\n";
  for (const auto& name : CommandNames())
    os << "  " << name << std::string(12 - std::min<size_t>(11, name.size()), ' ') << Commands().Get(name).summary
       << "\n";
  os << "\nglobal options:\n  --threads N  bound the whole process to N threads (default: all cores; in a Slurm job, "
        "SLURM_CPUS_PER_TASK)\n";
}

int UnknownCommand(const std::string& name) {
  try {
    FailUnknownName("command", name, CommandNames());
  } catch (const UnknownName& e) {
    std::cerr << "g2p: " << e.what() << "\nRun 'g2p --help' for usage.\n";
  }
  return kExitUsage;
}

std::vector<std::string> OptionNames(const po::options_description& desc) {
  std::vector<std::string> names;
  for (const auto& o : desc.options()) names.push_back("--" + o->long_name());
  return names;
}

// Values no option of g2p means: a negative number for an unsigned option (Boost wraps "-1" to
// 2⁶⁴ − 1 and a seed of -1 ran as 18446744073709551615) and a NaN or infinite number.
void CheckNumbers(const po::parsed_options& parsed, const po::variables_map& vm) {
  for (const auto& o : parsed.options) {
    if (o.value.empty() || !vm.count(o.string_key)) continue;
    const auto& v = vm[o.string_key].value();
    const std::string& text = o.value.front();
    if (v.type() == typeid(uint64_t) && text.find('-') != std::string::npos)
      throw UsageError("--" + o.string_key + " must be a non-negative integer, got '" + text + "'");
    if (v.type() == typeid(double) && !std::isfinite(boost::any_cast<double>(v)))
      throw UsageError("--" + o.string_key + " must be a finite number, got '" + text + "'");
  }
}

int RunCommand(const Command& cmd, const std::vector<std::string>& args, int global_threads) {
  po::options_description desc("options of 'g2p " + cmd.name + "'");
  po::positional_options_description positional;
  desc.add_options()("help,h", "show this help")("threads", po::value<int>()->default_value(global_threads),
                                                 "bound the process to N threads (0: all cores)");
  if (cmd.options) cmd.options(desc, positional);
  po::variables_map vm;
  try {
    // Boost's default style guesses an abbreviated option (--player for --players, --s for
    // --seed); a typo must be a usage error, not a silently different option.
    const int style = po::command_line_style::default_style & ~po::command_line_style::allow_guessing;
    const po::parsed_options parsed =
        po::command_line_parser(args).options(desc).positional(positional).style(style).run();
    po::store(parsed, vm);
    CheckNumbers(parsed, vm);
    if (vm.count("help")) {
      std::cout << "usage: " << Synopsis(cmd.name, desc, positional) << "\n" << cmd.summary << "\n\n" << desc;
      return 0;
    }
    po::notify(vm);
  } catch (const po::unknown_option& e) {
    const std::string guess = DidYouMean(e.get_option_name(), OptionNames(desc));
    std::cerr << "g2p " << cmd.name << ": unknown option '" << e.get_option_name() << "'"
              << (guess.empty() ? "." : "; did you mean '" + guess + "'?") << "\n"
              << desc;
    return kExitUsage;
  } catch (const po::error& e) {
    std::cerr << "g2p " << cmd.name << ": " << e.what() << "\nusage: " << Synopsis(cmd.name, desc, positional) << "\n";
    return kExitUsage;
  } catch (const UsageError& e) {
    std::cerr << "g2p " << cmd.name << ": " << e.what() << "\n";
    return kExitUsage;
  }
  // The one option main declares for every command (the commands' own are bound to their fields).
  const int threads = vm["threads"].as<int>();
  if (threads < 0) {
    std::cerr << "g2p " << cmd.name << ": --threads must be ≥ 0, got " << threads << "\n";
    return kExitUsage;
  }
  ThreadLimit limit(threads);
  try {
    return cmd.run(vm);
  } catch (const UsageError& e) {
    EndProgress();
    std::cerr << "g2p " << cmd.name << ": " << e.what() << "\n";
    return kExitUsage;
  } catch (const UnknownName& e) {  // a wrong task, learner, backbone… name given as a value
    EndProgress();
    std::cerr << "g2p " << cmd.name << ": " << e.what() << "\n";
    return kExitUsage;
  } catch (const std::filesystem::filesystem_error& e) {
    // The library's text ("filesystem error: cannot create directories: Not a directory [X]") in
    // the program's voice: the path, then what could not be done and why.
    EndProgress();
    std::cerr << "g2p " << cmd.name << ": error: " << e.path1().string() << ": " << FilesystemWhat(e) << "\n";
    return 1;
  } catch (const nlohmann::json::exception& e) {
    EndProgress();
    std::cerr << "g2p " << cmd.name << ": error: a JSON value is not what was expected (" << JsonWhat(e) << ")\n";
    return 1;
  } catch (const std::exception& e) {
    EndProgress();
    std::cerr << "g2p " << cmd.name << ": error: " << e.what() << "\n";
    return 1;
  }
}

// All cores, but inside a Slurm allocation the cores it grants (a node's cores are other jobs').
int DefaultThreads() {
  const char* granted = std::getenv("SLURM_CPUS_PER_TASK");
  if (!granted) return 0;
  char* end = nullptr;
  const long n = std::strtol(granted, &end, 10);
  return end != granted && *end == '\0' && n > 0 && n < 4096 ? static_cast<int>(n) : 0;
}

}  // namespace

int Main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  int threads = DefaultThreads();
  // Global options before the command.
  while (!args.empty() && args[0].starts_with("-")) {
    const std::string a = args[0];
    if (a == "--help" || a == "-h") {
      PrintUsage(std::cout);
      return 0;
    }
    if (a == "--version") {
      std::cout << "g2p " << Version() << " (git " << GitHash() << ")\n";
      return 0;
    }
    if (a == "--threads" && args.size() >= 2) {
      try {
        threads = std::stoi(args[1]);
      } catch (const std::exception&) {
        std::cerr << "g2p: --threads expects a whole number, got '" << args[1] << "'\n";
        return kExitUsage;
      }
      args.erase(args.begin(), args.begin() + 2);
      continue;
    }
    std::cerr << "g2p: unknown option '" << a << "'. Global options: --help, --version, --threads N.\n";
    return kExitUsage;
  }
  if (args.empty()) {
    PrintUsage(std::cerr);
    return kExitUsage;
  }
  if (const Command* c = Commands().Find(args[0])) {
    HandleTerminationSignals("g2p " + args[0]);
    return RunCommand(*c, {args.begin() + 1, args.end()}, threads);
  }
  return UnknownCommand(args[0]);
}

}  // namespace g2p::cli

int main(int argc, char** argv) {
  return g2p::cli::Main(argc, argv);
}
