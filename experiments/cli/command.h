// A `g2p` subcommand: its name, one-line summary, its options and what it runs. Each command's
// file registers it (G2P_REGISTER_COMMANDS at the bottom), so adding a command touches one file;
// its usage line is generated from its option table, so the two cannot drift apart.
#pragma once

#include <boost/program_options.hpp>
#include <functional>
#include <string>
#include <vector>

#include "core/io/output_lock.h"
#include "core/util/config.h"
#include "core/util/registry.h"

namespace g2p::cli {

namespace po = boost::program_options;

struct Command {
  std::string name;
  std::string summary;
  // Adds the command's options and positional arguments (--help and --threads are added for it).
  std::function<void(po::options_description&, po::positional_options_description&)> options;
  std::function<int(const po::variables_map&)> run;  // returns the exit code
};

// Every registered command, listed by `g2p --help` in name order.
Registry<Command>& Commands();

// "g2p NAME POSITIONAL... --required ARG [--optional ARG] [--flag]", from the option table.
std::string Synopsis(const std::string& name, const po::options_description& desc,
                     const po::positional_options_description& positional);

struct CommandRegistrar {
  explicit CommandRegistrar(std::vector<Command> commands);
  explicit CommandRegistrar(Command command) : CommandRegistrar(std::vector<Command>{std::move(command)}) {}
};
#define G2P_CLI_CONCAT2(a, b) a##b
#define G2P_CLI_CONCAT(a, b) G2P_CLI_CONCAT2(a, b)
// At namespace scope in the command's file: G2P_REGISTER_COMMANDS(RobotCommands) registers what
// RobotCommands() returns (one Command or a vector of them). The g2p program links its library
// whole, so a registration nothing else references is kept.
#define G2P_REGISTER_COMMANDS(factory) \
  static const ::g2p::cli::CommandRegistrar G2P_CLI_CONCAT(g2p_command_registrar_, __LINE__)(factory())

// Exit codes: 0 success, 1 a failure while running, 2 a usage error (unknown command, option or value).
inline constexpr int kExitUsage = 2;

// Thrown for usage errors found while running (an unknown bench suite, say); main exits 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The values of a repeatable "--set key=value" option, each naming "--set" as where it came from.
std::vector<Setting> SettingsOf(const std::vector<std::string>& assignments, const std::string& option = "set");

// The lock on a command's file output (OutputLock::File), checked first to be no folder: the
// work would otherwise be lost at the final rename onto it.
OutputLock FileOutput(const std::string& path, const std::string& option);

// A progress line on stderr, redrawn in place ("\r"). EndProgress() ends it with a newline if
// one is open; main calls it before printing an error, so the message starts a line of its own.
void ShowProgress(const std::string& line);
void EndProgress();

}  // namespace g2p::cli
