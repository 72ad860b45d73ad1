// A `g2p` subcommand: its name, one-line summary, its options and what it runs.
#pragma once

#include <boost/program_options.hpp>
#include <functional>
#include <string>
#include <vector>

namespace g2p::cli {

namespace po = boost::program_options;

struct Command {
  std::string name;
  std::string summary;
  std::string usage;  // e.g. "g2p bench SUITE [--threads N] [--json]"
  // Adds the command's options and positional arguments (--help and --threads are added for it).
  std::function<void(po::options_description&, po::positional_options_description&)> options;
  std::function<int(const po::variables_map&)> run;  // returns the exit code
};

// Every command of the program, in the order `g2p --help` lists them.
const std::vector<Command>& Commands();
std::vector<Command> KitchenCommands();  // kitchen_commands.cc: play, inspect, segment
Command RenderCommand();                 // render_command.cc (the one file that includes OpenCV)
Command ExtractCommand();                // extract_command.cc
Command AnalyzeCommand();                // analyze_command.cc
std::vector<Command> RobotCommands();    // robot_commands.cc: demos, eval
std::vector<Command> AffordanceCommands();  // affordance_commands.cc: features, pretrain, affordance
Command ReproduceCommand();  // reproduce_command.cc: the main job

// The closest of `candidates` to `word` by edit distance, or "" if none is close.
std::string DidYouMean(const std::string& word, const std::vector<std::string>& candidates);

// Exit codes: 0 success, 1 a failure while running, 2 a usage error (unknown command, option or value).
inline constexpr int kExitUsage = 2;

// Thrown for usage errors found while running (an unknown bench suite, say); main exits 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace g2p::cli
