// ConfigSchema: a settings struct's fields registered by name, with their type, default and help,
// so INI files and `--set key=value` can set any of them, an unknown key is refused with a
// did-you-mean, and a run's identity is the canonical text of every key (its config hash).
//
//   struct PretrainOptions { int64_t steps = 2000; double lr = 1e-3; };
//   ConfigSchema s("pretrain");
//   s.Add("steps", &o.steps, "optimiser steps");
//   s.Add("lr", &o.lr, "peak learning rate");
//   s.Set("lr", "3e-4", "--set");   // parses, or throws naming the key, the value and the type
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace g2p {

// "key=value" split at the first '=' (an error naming `where` otherwise).
std::pair<std::string, std::string> SplitAssignment(const std::string& assignment, const std::string& where = "");

// One key's value as given, with where it came from (a file and line, "--set"), for errors.
struct Setting {
  std::string key, value, where;
};

class ConfigSchema {
 public:
  struct Key {
    std::string name, type, default_value, help;
    std::function<void(const std::string&)> set;  // parses text into the field, throws on bad text
    std::function<std::string()> get;             // the field as canonical text
    bool inference = false;                       // how a trained model acts, not what it learns
    std::optional<std::string> omitted_value;     // see MarkOmittedAt
    std::optional<double> at_least;               // see MarkAtLeast
  };

  // Which keys a canonical text holds: all, those that decide what training learns (a training
  // run's identity), or those marked inference-time (a sampler, the actions executed per chunk),
  // which an evaluation may set on a trained model without retraining it.
  enum class Part { kAll, kTraining, kInference };

  explicit ConfigSchema(std::string what) : what_(std::move(what)) {}

  // The field's current value becomes its documented default.
  void Add(const std::string& name, bool* field, const std::string& help);
  void Add(const std::string& name, int* field, const std::string& help);
  void Add(const std::string& name, int64_t* field, const std::string& help);
  void Add(const std::string& name, uint64_t* field, const std::string& help);
  void Add(const std::string& name, double* field, const std::string& help);
  void Add(const std::string& name, std::string* field, const std::string& help);
  // A list of integers written "64,128,256" (no spaces needed; an empty list is refused).
  void Add(const std::string& name, std::vector<int64_t>* field, const std::string& help);

  // Marks registered keys as inference-time (see Part); an unregistered name is a programming error.
  void MarkInference(const std::vector<std::string>& names);
  bool IsInference(const std::string& name) const;
  // Marks keys the canonical text leaves out while they hold their default: keys added after runs
  // were stored, so those runs keep their identity (their hashes, their resumable stages) and only
  // a run that sets such a key is a new one. An unregistered name is a programming error.
  void MarkOmittedAtDefault(const std::vector<std::string>& names);
  // The same for a key whose stored runs held `legacy`, not the default: a changed behaviour kept
  // behind a version key (legacy "1", default "2"), so a stored run's canonical text, which does
  // not name the key, still means the old behaviour, and every new run is a new one. The value is
  // canonical text (as Get writes it); an unregistered name is a programming error.
  void MarkOmittedAt(const std::string& name, const std::string& legacy);

  // Refuses a value below `min` for these numeric keys when set (a negative learning rate or
  // weight decay, say), naming the key; an unregistered name is a programming error.
  void MarkAtLeast(const std::vector<std::string>& names, double min);

  // `where` names the origin in errors ("experiments/configs/quick.ini:7", "--set").
  void Set(const std::string& name, const std::string& value, const std::string& where = "");
  // "key=value" (as --set takes it).
  void SetAssignment(const std::string& assignment, const std::string& where = "");
  // Sets every key named in canonical text (another run's Canonical()); lines naming no key of
  // this schema (a run's seed, its data hash) are not settings and are left alone. A key marked
  // omitted that the text does not name is set to its omitted value: the text was written while
  // it held that value, or before the key existed.
  void SetCanonical(const std::string& canonical, const std::string& where);
  std::string Get(const std::string& name) const;
  bool Has(const std::string& name) const { return Find(name) != nullptr; }
  const std::vector<Key>& keys() const { return keys_; }
  const std::string& what() const { return what_; }

  // "name=value" lines in key order: what a config hash is computed over.
  std::string Canonical(Part part = Part::kAll) const;

 private:
  const Key* Find(const std::string& name) const;
  Key& Registered(const std::string& name, const char* marking);  // throws naming the marking
  void AddKey(Key key);
  std::string what_;
  std::vector<Key> keys_;
};

// The keys whose values differ between two canonical texts ("name=value" lines, as Canonical()
// writes them), as "lr: 0.001 here, 0.5 there"; empty when identical.
std::vector<std::string> CanonicalDifferences(const std::string& here, const std::string& there);

// Text of a double that reads back to the same value (17 significant digits, trimmed).
std::string CanonicalDouble(double v);

}  // namespace g2p
