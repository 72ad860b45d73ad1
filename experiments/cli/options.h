// A command's options bound to the fields of its arguments struct: each option has one name, one
// default (the field's value when it is declared, so the struct is where defaults live) and one
// help text, and the command's code reads fields, not `vm["name"].as<T>()`. The keys of a
// ConfigSchema join as options of their own (`--eval-every` for the key `eval_every`), with the
// schema's default, help and parser, so a key the experiment files also set has the same default
// and the same checks on the command line.
//
//   struct PredictArgs { std::string checkpoint, out; int k = 32; };
//   void Declare(OptionBinder& o, PredictArgs& a) {
//     o.Required("checkpoint", &a.checkpoint, "heads checkpoint").Add("k", &a.k, "readout peaks");
//   }
//   G2P_REGISTER_COMMANDS([] { return BoundCommand<PredictArgs>("predict", "…", Declare, RunPredict); });
#pragma once

#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "experiments/cli/command.h"

namespace g2p::cli {

class OptionBinder {
 public:
  struct SchemaOption {  // an option Schema() declared, set into its schema once parsed
    std::string option, key;
    ConfigSchema* schema;
  };
  OptionBinder(po::options_description& d, po::positional_options_description& p,
               std::vector<SchemaOption>* schema_options)
      : d_(d), p_(p), schema_options_(*schema_options) {}

  // An optional option whose default is the field's current value.
  template <typename T>
  OptionBinder& Add(const char* name, T* field, const char* help) {
    auto* v = po::value<T>(field);
    if constexpr (IsVector<T>::value)
      v->multitoken()->default_value(*field, Text(*field));
    else
      v->default_value(*field);
    d_.add_options()(name, v, help);
    return *this;
  }
  // An option that must be given.
  template <typename T>
  OptionBinder& Required(const char* name, T* field, const char* help) {
    auto* v = po::value<T>(field)->required();
    if constexpr (IsVector<T>::value) v->multitoken();
    d_.add_options()(name, v, help);
    return *this;
  }
  // An option without a default: the field is empty unless it is given.
  template <typename T>
  OptionBinder& Maybe(const char* name, std::optional<T>* field, const char* help) {
    auto* v = po::value<T>()->notifier([field](const T& x) { *field = x; });
    if constexpr (IsVector<T>::value) v->multitoken();
    d_.add_options()(name, v, help);
    return *this;
  }
  // A repeatable option (`--set a=1 --set b=2`, or several values after one): empty unless given.
  template <typename T>
  OptionBinder& Repeated(const char* name, std::vector<T>* field, const char* help) {
    d_.add_options()(name, po::value<std::vector<T>>(field)->multitoken(), help);
    return *this;
  }
  // A switch: true when given.
  OptionBinder& Flag(const char* name, bool* field, const char* help) {
    d_.add_options()(name, po::bool_switch(field), help);
    return *this;
  }
  // The next `count` positional arguments (−1: all the rest) go to option `name`.
  OptionBinder& Positional(const char* name, int count) {
    p_.add(name, count);
    return *this;
  }
  // The schema's keys (all when `keys` is empty) as options: --KEY with dashes for underscores,
  // parsed by the schema when given; a value it refuses is a usage error naming the option.
  OptionBinder& Schema(ConfigSchema* schema, const std::vector<std::string>& keys = {});
  // Sets each schema option the command line gave into its schema (a refusal is a UsageError).
  static void SetGiven(const po::variables_map& vm, const std::vector<SchemaOption>& options);

 private:
  template <typename T>
  struct IsVector : std::false_type {};
  template <typename T>
  struct IsVector<std::vector<T>> : std::true_type {};
  template <typename T>
  static std::string Text(const std::vector<T>& v) {
    std::ostringstream os;
    for (size_t i = 0; i < v.size(); ++i) os << (i ? " " : "") << v[i];
    return os.str();
  }
  po::options_description& d_;
  po::positional_options_description& p_;
  std::vector<SchemaOption>& schema_options_;
};

// Which options the command line gave (an option left at its default was not given).
class GivenOptions {
 public:
  explicit GivenOptions(const po::variables_map& vm) : vm_(vm) {}
  bool operator()(const std::string& option) const { return vm_.count(option) && !vm_[option].defaulted(); }
  // --threads, which main declares for every command and applies to the process before it runs.
  int Threads() const { return vm_["threads"].as<int>(); }

 private:
  const po::variables_map& vm_;
};

// A command whose options `declare` binds to the fields of one `Args`, which `run` then reads.
template <typename Args>
Command BoundCommand(std::string name, std::string summary, void (*declare)(OptionBinder&, Args&),
                     int (*run)(const Args&, const GivenOptions&)) {
  struct Bound {
    Args args;
    std::vector<OptionBinder::SchemaOption> schema_options;
  };
  auto bound = std::make_shared<Bound>();  // one per process: a g2p process runs one command
  return {std::move(name), std::move(summary),
          [bound, declare](po::options_description& d, po::positional_options_description& p) {
            bound->schema_options.clear();
            OptionBinder binder(d, p, &bound->schema_options);
            declare(binder, bound->args);
          },
          [bound, run](const po::variables_map& vm) {
            OptionBinder::SetGiven(vm, bound->schema_options);
            return run(bound->args, GivenOptions(vm));
          }};
}

}  // namespace g2p::cli
