// Typed config keys: parsing with errors that name the key, the value and what was expected.
#include "core/util/config.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>

#include "core/util/registry.h"

namespace g2p {
namespace {

template <typename T>
bool ParseNumber(const std::string& text, T* out) {
  const char* end = text.data() + text.size();
  if constexpr (std::is_floating_point_v<T>) {
    char* stop = nullptr;
    const double v = std::strtod(text.c_str(), &stop);
    // NaN and ±∞ parse, but no key means them: a NaN learning rate would train NaNs.
    if (text.empty() || stop != end || !std::isfinite(v)) return false;
    *out = v;
    return true;
  } else {
    const auto r = std::from_chars(text.data(), end, *out);
    return !text.empty() && r.ec == std::errc() && r.ptr == end;
  }
}

std::map<std::string, std::string> ParseCanonical(const std::string& canonical) {
  std::map<std::string, std::string> m;
  std::istringstream in(canonical);
  for (std::string line; std::getline(in, line);) {
    const size_t eq = line.find('=');
    if (eq != std::string::npos) m[line.substr(0, eq)] = line.substr(eq + 1);
  }
  return m;
}

template <typename T>
ConfigSchema::Key NumberKey(const std::string& name, T* field, const std::string& help, const char* type) {
  ConfigSchema::Key k;
  k.name = name;
  k.type = type;
  k.help = help;
  k.get = [field] {
    if constexpr (std::is_floating_point_v<T>) return CanonicalDouble(*field);
    else return std::to_string(*field);
  };
  k.set = [field, name, type](const std::string& text) {
    T v{};
    if (!ParseNumber(text, &v)) throw Error(Str("key '", name, "' expects ", type, ", got '", text, "'"));
    *field = v;
  };
  k.default_value = k.get();
  return k;
}

}  // namespace

std::string CanonicalDouble(double v) {
  char buf[32];
  for (int precision = 6; precision <= 17; ++precision) {  // the shortest text that reads back exactly
    std::snprintf(buf, sizeof(buf), "%.*g", precision, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

void ConfigSchema::AddKey(Key key) {
  if (Find(key.name)) throw Error(Str(what_, ": key '", key.name, "' registered twice"));
  keys_.push_back(std::move(key));
}

void ConfigSchema::Add(const std::string& name, bool* field, const std::string& help) {
  Key k{name, "a boolean (true|false)", *field ? "true" : "false", help, {}, {}};
  k.get = [field] { return std::string(*field ? "true" : "false"); };
  k.set = [field, name](const std::string& text) {
    if (text == "true" || text == "1" || text == "on" || text == "yes") *field = true;
    else if (text == "false" || text == "0" || text == "off" || text == "no") *field = false;
    else throw Error(Str("key '", name, "' expects true or false, got '", text, "'"));
  };
  AddKey(std::move(k));
}
void ConfigSchema::Add(const std::string& name, int* field, const std::string& help) {
  AddKey(NumberKey(name, field, help, "an integer"));
}
void ConfigSchema::Add(const std::string& name, int64_t* field, const std::string& help) {
  AddKey(NumberKey(name, field, help, "an integer"));
}
void ConfigSchema::Add(const std::string& name, uint64_t* field, const std::string& help) {
  AddKey(NumberKey(name, field, help, "a non-negative integer"));
}
void ConfigSchema::Add(const std::string& name, double* field, const std::string& help) {
  AddKey(NumberKey(name, field, help, "a finite number"));
}
void ConfigSchema::Add(const std::string& name, std::string* field, const std::string& help) {
  Key k{name, "text", *field, help, {}, {}};
  k.get = [field] { return *field; };
  k.set = [field](const std::string& text) { *field = text; };
  AddKey(std::move(k));
}

void ConfigSchema::Add(const std::string& name, std::vector<int64_t>* field, const std::string& help) {
  Key k{name, "a list of integers (a,b,c)", "", help, {}, {}};
  k.get = [field] {
    std::string text;
    for (size_t i = 0; i < field->size(); ++i) {
      if (i) text += ',';
      text += std::to_string((*field)[i]);
    }
    return text;
  };
  k.set = [field, name](const std::string& text) {
    std::vector<int64_t> values;
    std::istringstream in(text);
    for (std::string item; std::getline(in, item, ',');) {
      item.erase(0, item.find_first_not_of(' '));
      item.erase(item.find_last_not_of(' ') + 1);
      int64_t v = 0;
      if (!ParseNumber(item, &v))
        throw Error(Str("key '", name, "' expects a list of integers (a,b,c), got '", text, "'"));
      values.push_back(v);
    }
    if (values.empty()) throw Error(Str("key '", name, "' expects a list of integers (a,b,c), got '", text, "'"));
    *field = std::move(values);
  };
  k.default_value = k.get();
  AddKey(std::move(k));
}

const ConfigSchema::Key* ConfigSchema::Find(const std::string& name) const {
  for (const Key& k : keys_)
    if (k.name == name) return &k;
  return nullptr;
}

void ConfigSchema::Set(const std::string& name, const std::string& value, const std::string& where) {
  const std::string prefix = where.empty() ? "" : where + ": ";
  const Key* k = Find(name);
  if (!k) {
    std::vector<std::string> names;
    for (const Key& key : keys_) names.push_back(key.name);
    try {
      FailUnknownName(what_ + " key", name, names);
    } catch (const UnknownName& e) {
      throw UnknownName(prefix + e.what());
    }
  }
  const std::string before = k->at_least ? k->get() : "";  // restored if the bound refuses the value
  try {
    k->set(value);
  } catch (const Error& e) {
    throw Error(prefix + what_ + " " + e.what());
  }
  if (k->at_least && !(std::stod(k->get()) >= *k->at_least)) {
    k->set(before);  // a refused value leaves the key as it was
    throw Error(
        Str(prefix, what_, " key '", name, "' must be at least ", CanonicalDouble(*k->at_least), ", got ", value));
  }
}

std::pair<std::string, std::string> SplitAssignment(const std::string& assignment, const std::string& where) {
  const size_t eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw Error(Str(where.empty() ? "" : where + ": ", "expected key=value, got '", assignment, "'"));
  return {assignment.substr(0, eq), assignment.substr(eq + 1)};
}

void ConfigSchema::SetAssignment(const std::string& assignment, const std::string& where) {
  const auto [key, value] = SplitAssignment(assignment, where);
  Set(key, value, where);
}

void ConfigSchema::SetCanonical(const std::string& canonical, const std::string& where) {
  const auto named = ParseCanonical(canonical);
  for (const Key& k : keys_)
    if (k.omitted_value && named.count(k.name) == 0) Set(k.name, *k.omitted_value, where);
  for (const auto& [key, value] : named)
    if (Has(key)) Set(key, value, where);
}

std::string ConfigSchema::Get(const std::string& name) const {
  const Key* k = Find(name);
  if (!k) throw Error(Str(what_, ": no key '", name, "'"));
  return k->get();
}

ConfigSchema::Key& ConfigSchema::Registered(const std::string& name, const char* marking) {
  auto it = std::find_if(keys_.begin(), keys_.end(), [&](const Key& k) { return k.name == name; });
  if (it == keys_.end()) throw Error(Str(what_, ": cannot mark unregistered key '", name, "' ", marking));
  return *it;
}

void ConfigSchema::MarkInference(const std::vector<std::string>& names) {
  for (const std::string& name : names) Registered(name, "inference-time").inference = true;
}

void ConfigSchema::MarkAtLeast(const std::vector<std::string>& names, double min) {
  for (const std::string& name : names) {
    Key& k = Registered(name, "with a lower bound");
    if (k.type != "an integer" && k.type != "a non-negative integer" && k.type != "a finite number")
      throw Error(Str(what_, ": cannot bound key '", name, "' of type ", k.type));
    k.at_least = min;
  }
}

void ConfigSchema::MarkOmittedAtDefault(const std::vector<std::string>& names) {
  for (const std::string& name : names) {
    Key& k = Registered(name, "omitted at its default");
    k.omitted_value = k.default_value;
  }
}

void ConfigSchema::MarkOmittedAt(const std::string& name, const std::string& legacy) {
  Key& k = Registered(name, "omitted at a legacy value");
  const std::string current = k.get();
  try {
    k.set(legacy);
  } catch (const Error& e) {
    throw Error(Str(what_, ": key '", name, "' cannot hold the legacy value: ", e.what()));
  }
  k.omitted_value = k.get();
  k.set(current);
}

bool ConfigSchema::IsInference(const std::string& name) const {
  const Key* k = Find(name);
  return k && k->inference;
}

std::string ConfigSchema::Canonical(Part part) const {
  std::vector<std::pair<std::string, std::string>> kv;
  for (const Key& k : keys_) {
    const std::string value = k.get();
    if (k.omitted_value && value == *k.omitted_value) continue;
    if (part == Part::kAll || (part == Part::kInference) == k.inference) kv.emplace_back(k.name, value);
  }
  std::sort(kv.begin(), kv.end());
  std::string s;
  for (const auto& [k, v] : kv) s += k + "=" + v + "\n";
  return s;
}

std::vector<std::string> CanonicalDifferences(const std::string& here_text, const std::string& there_text) {
  const auto here = ParseCanonical(here_text), there = ParseCanonical(there_text);
  std::vector<std::string> out;
  for (const auto& [k, v] : here) {
    const auto it = there.find(k);
    if (it == there.end()) out.push_back(k + ": " + v + " here, absent there");
    else if (it->second != v) out.push_back(k + ": " + v + " here, " + it->second + " there");
  }
  for (const auto& [k, v] : there)
    if (!here.count(k)) out.push_back(k + ": absent here, " + v + " there");
  return out;
}

}  // namespace g2p
