#include "app/schema.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

namespace cp::schema {

bool Range::contains(double v) const {
  if (lo_open ? !(v > lo) : !(v >= lo)) return false;
  if (hi_open ? !(v < hi) : !(v <= hi)) return false;
  return true;
}

namespace {
// Bounds as written in a file: 1e13, not 10000000000000 (values up to 1e6 as they are).
std::string bound(double v) {
  if (std::abs(v) <= 1e6 && v == std::floor(v)) return fmt::format("{}", v);
  std::string s = fmt::format("{:g}", v);
  for (const char* from : {"e+0", "e+", "e-0"}) {
    const size_t p = s.find(from);
    if (p != std::string::npos) s.replace(p, std::string(from).size(), from[1] == '-' ? "e-" : "e");
  }
  return s;
}
}  // namespace

std::string Range::violated_by(double v) const {
  if (!cap) return text();
  if (!(v <= hi)) return "at most " + bound(hi);
  Range lower = *this;
  lower.hi = HUGE_VAL, lower.cap = false;
  return lower.text();
}

std::string Range::text() const {
  if (cap) {
    Range lower = *this;
    lower.hi = HUGE_VAL, lower.cap = false;
    return (lower.bounded() ? lower.text() + ", " : "") + "at most " + bound(hi);
  }
  const bool fl = std::isfinite(lo), fh = std::isfinite(hi);
  if (fl && fh) return fmt::format("in {}{}, {}{}", lo_open ? "(" : "[", bound(lo), bound(hi), hi_open ? ")" : "]");
  if (fl) return fmt::format("{} {}", lo_open ? ">" : ">=", bound(lo));
  if (fh) return fmt::format("{} {}", hi_open ? "<" : "<=", bound(hi));
  return "any";
}

// ----------------------------------------------------------------------------------------------- Document
Document Document::parse(const std::string& text, const std::string& name) {
  Document d;
  d.name_ = name;
  d.text_ = text;
  try {
    d.root_ = toml::parse(text, name);
  } catch (const toml::parse_error& e) {
    throw InputError(fmt::format("{}: line {}: {}", name, e.source().begin.line, e.description()));
  }
  if (d.root_.empty()) throw InputError(name + ": no keys (an empty or comments-only file)");
  return d;
}

Document Document::load(const std::string& path, const std::string& what) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw InputError(path + ": is a directory, not a " + what);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open " + what);
  std::stringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw InputError(path + ": cannot read " + what);
  return parse(ss.str(), path);
}

int Document::line(const std::string& key) const {
  const auto it = set_.find(key);
  return it == set_.end() ? 0 : it->second;
}

void Document::mark(const std::string& key, const toml::node& n) { set_[key] = (int)n.source().begin.line; }

std::string key_message(const std::string& file, int line, const std::string& key, const std::string& what) {
  return line > 0 ? fmt::format("{}: line {}: key '{}': {}", file, line, key, what) : fmt::format("{}: key '{}': {}", file, key, what);
}

std::string key_message(const std::string& file, const std::map<std::string, int>& set, const std::string& key,
                        const std::string& what) {
  const auto it = set.find(key);
  return key_message(file, it != set.end() ? it->second : 0, key, what);
}

void Document::fail(const std::string& key, const std::string& what, const toml::node* at) const {
  int l = line(key);
  if (!l && at) l = (int)at->source().begin.line;
  throw InputError(key_message(name_, l, key, what));
}

void Document::warn(const std::string& key, const std::string& what) { warnings_.push_back(key_message(name_, line(key), key, what)); }

namespace {
// "state[1].prepare.eta" -> "state[].prepare.eta": the documented form of a key.
std::string documented(const std::string& key) {
  std::string o;
  for (size_t i = 0; i < key.size(); ++i) {
    o += key[i];
    if (key[i] == '[') {
      while (i + 1 < key.size() && key[i + 1] != ']') ++i;
    }
  }
  return o;
}
size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<size_t> d(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) d[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t prev = d[0];
    d[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t cur = d[j];
      d[j] = std::min({d[j] + 1, d[j - 1] + 1, prev + (a[i - 1] == b[j - 1] ? 0 : 1)});
      prev = cur;
    }
  }
  return d[b.size()];
}
std::string last_part(const std::string& k) { return k.substr(k.rfind('.') == std::string::npos ? 0 : k.rfind('.') + 1); }
std::string parent_of(const std::string& k) { return k.rfind('.') == std::string::npos ? "" : k.substr(0, k.rfind('.')); }
}  // namespace

std::string suggestion(const std::string& key, const std::vector<std::string>& known) {
  const std::string k = documented(key);
  std::string best;
  size_t bd = std::numeric_limits<size_t>::max();
  // The same name in another section (a key put under the wrong header), else the nearest spelling.
  for (const std::string& c : known)
    if (last_part(c) == last_part(k) && c != k) return c;
  std::set<std::string> sections;
  for (const std::string& c : known) {
    for (std::string p = c; !p.empty(); p = parent_of(p)) sections.insert(p);
  }
  for (const std::string& c : sections) {
    const size_t dd = edit_distance(k, c);
    if (dd < bd) bd = dd, best = c;
  }
  const size_t allowed = std::max<size_t>(2, last_part(k).size() / 3);
  return bd <= allowed ? best : "";
}

void Document::fail_unknown(const std::string& key, const toml::node& at, bool section) const {
  std::string what = section ? "unknown section" : "unknown key";
  const auto mv = moved.find(documented(key));
  if (mv != moved.end()) {
    what += " (" + mv->second + ")";
  } else {
    const std::string s = suggestion(key, known);
    if (!s.empty()) what += "; did you mean '" + s + "'?";
  }
  fail(key, what, &at);
}

// ----------------------------------------------------------------------------------------------- values
std::string format_number(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  // The shortest %g text that reads back to v, with its exponent written as TOML does ("3e9", "5e-5"); the plain
  // decimal form when it is as short (20.0, 2650.0, 0.005).
  std::string g;
  for (int p = 1; p <= 17; ++p) {
    g = fmt::format("{:.{}g}", v, p);
    if (std::strtod(g.c_str(), nullptr) == v) break;
  }
  const size_t e = g.find('e');
  if (e != std::string::npos) {
    std::string mant = g.substr(0, e), ex = g.substr(e + 1);
    const bool neg = ex[0] == '-';
    ex = ex.substr(1);
    while (ex.size() > 1 && ex[0] == '0') ex.erase(0, 1);
    g = mant + "e" + (neg ? "-" : "") + ex;
    const std::string plain = fmt::format("{}", v);
    if (plain.find('e') == std::string::npos && plain.size() <= g.size() + 1) g = plain;
  }
  if (g.find_first_of(".e") == std::string::npos) g += ".0";
  return g;
}

namespace {
std::string toml_string(const std::string& s) {
  std::string o = "\"";
  for (char ch : s) o += (ch == '"' || ch == '\\') ? std::string("\\") + ch : std::string(1, ch);
  return o + "\"";
}
}  // namespace

std::string format_value(const Ref& r) {
  struct V {
    std::string operator()(double* v) const { return format_number(*v); }
    std::string operator()(uint64_t* v) const { return std::to_string(*v); }
    std::string operator()(int* v) const { return std::to_string(*v); }
    std::string operator()(bool* v) const { return *v ? "true" : "false"; }
    std::string operator()(std::string* v) const { return toml_string(*v); }
    std::string operator()(std::vector<double>* v) const {
      std::string s = "[";
      for (size_t k = 0; k < v->size(); ++k) s += (k ? ", " : "") + format_number((*v)[k]);
      return s + "]";
    }
    std::string operator()(std::vector<std::string>* v) const {
      std::string s = "[";
      for (size_t k = 0; k < v->size(); ++k) s += (k ? ", " : "") + toml_string((*v)[k]);
      return s + "]";
    }
    std::string operator()(SplitOrientation* v) const { return toml_string(to_string(*v)); }
    std::string operator()(Grading* g) const {
      std::string s = "[";
      for (size_t k = 0; k < g->d.size(); ++k) s += fmt::format("{}[{}, {}]", k ? ", " : "", format_number(g->d[k]), format_number(g->passing[k]));
      return s + "]";
    }
  };
  return std::visit(V{}, r);
}

std::string type_name(const Ref& r, const std::vector<std::string>& choices) {
  struct V {
    bool choice;
    std::string operator()(double*) const { return "number"; }
    std::string operator()(uint64_t*) const { return "integer"; }
    std::string operator()(int*) const { return "integer"; }
    std::string operator()(bool*) const { return "boolean"; }
    std::string operator()(std::string*) const { return choice ? "choice" : "string"; }
    std::string operator()(std::vector<double>*) const { return "array of numbers"; }
    std::string operator()(std::vector<std::string>*) const { return choice ? "array of choices" : "array of strings"; }
    std::string operator()(SplitOrientation*) const { return "choice"; }
    std::string operator()(Grading*) const { return "array of [diameter, passing]"; }
  };
  return std::visit(V{!choices.empty()}, r);
}

namespace {
std::string choice_list(const std::vector<std::string>& c) {
  std::string s;
  for (size_t k = 0; k < c.size(); ++k) s += (k ? (k + 1 == c.size() ? " or " : ", ") : "") + c[k];
  return s;
}
double number(const toml::node& n, Document& d, const std::string& key, const Range& range, const char* what = "a number") {
  const auto v = n.is_number() ? n.value<double>() : std::nullopt;
  if (!v) d.fail(key, std::string("expected ") + what, &n);
  if (!std::isfinite(*v)) d.fail(key, "must be finite (got " + format_number(*v) + ")", &n);
  if (!range.contains(*v)) d.fail(key, "must be " + range.violated_by(*v) + " (got " + format_number(*v) + ")", &n);
  return *v;
}
int64_t integer(const toml::node& n, Document& d, const std::string& key, const Range& range, int64_t lo, int64_t hi) {
  const auto v = n.value_exact<int64_t>();
  if (!v) {
    if (n.is_floating_point()) d.fail(key, "expected an integer (got " + format_number(*n.value<double>()) + ")", &n);
    d.fail(key, "expected an integer", &n);
  }
  if (!range.contains((double)*v)) d.fail(key, "must be " + range.violated_by((double)*v) + " (got " + std::to_string(*v) + ")", &n);
  if (*v < lo) d.fail(key, fmt::format("must be at least {} (got {})", lo, *v), &n);
  if (*v > hi) d.fail(key, fmt::format("must be at most {} (got {})", hi, *v), &n);
  return *v;
}
std::string text(const toml::node& n, Document& d, const std::string& key, const std::vector<std::string>& choices) {
  const auto v = n.value_exact<std::string>();
  if (!v) d.fail(key, choices.empty() ? "expected a string" : "expected a string: " + choice_list(choices), &n);
  if (!choices.empty() && std::find(choices.begin(), choices.end(), *v) == choices.end()) {
    std::string what = "must be one of " + choice_list(choices) + " (got '" + *v + "')";
    const std::string s = suggestion(*v, choices);
    if (!s.empty()) what += "; did you mean '" + s + "'?";
    d.fail(key, what, &n);
  }
  return *v;
}
const toml::array& list(const toml::node& n, Document& d, const std::string& key, const char* what, bool may_be_empty) {
  const toml::array* a = n.as_array();
  if (!a) d.fail(key, std::string("expected an array of ") + what, &n);
  if (a->empty() && !may_be_empty) d.fail(key, std::string("expected a non-empty array of ") + what, &n);
  return *a;
}
}  // namespace

void read_value(const Ref& r, const toml::node& n, Document& d, const std::string& key, const Range& range,
                const std::vector<std::string>& choices, bool may_be_empty) {
  struct V {
    const toml::node& n;
    Document& d;
    const std::string& key;
    const Range& range;
    const std::vector<std::string>& choices;
    bool may_be_empty;
    void operator()(double* v) const { *v = number(n, d, key, range); }
    void operator()(uint64_t* v) const { *v = (uint64_t)integer(n, d, key, range, 0, std::numeric_limits<int64_t>::max()); }
    void operator()(int* v) const {
      *v = (int)integer(n, d, key, range, std::numeric_limits<int>::min(), std::numeric_limits<int>::max());
    }
    void operator()(bool* v) const {
      const auto b = n.value_exact<bool>();
      if (!b) d.fail(key, "expected true or false", &n);
      *v = *b;
    }
    void operator()(std::string* v) const { *v = text(n, d, key, choices); }
    void operator()(std::vector<double>* v) const {
      v->clear();
      for (const toml::node& e : list(n, d, key, "numbers", may_be_empty)) v->push_back(number(e, d, key, range, "an array of numbers"));
    }
    void operator()(std::vector<std::string>* v) const {
      v->clear();
      for (const toml::node& e : list(n, d, key, "strings", may_be_empty)) {
        const std::string s = text(e, d, key, choices);
        if (std::find(v->begin(), v->end(), s) != v->end()) d.fail(key, "'" + s + "' appears twice", &e);
        v->push_back(s);
      }
    }
    void operator()(SplitOrientation* v) const { *v = split_orientation_from_string(text(n, d, key, choices)); }
    void operator()(Grading* g) const {
      Grading out;
      for (const toml::node& row : list(n, d, key, "[diameter_m, fraction_passing] pairs", false)) {
        const toml::array* p = row.as_array();
        if (!p || p->size() != 2) d.fail(key, "each row must be [diameter_m, fraction_passing]", &row);
        out.d.push_back(number((*p)[0], d, key, any(), "[diameter_m, fraction_passing] numbers"));
        out.passing.push_back(number((*p)[1], d, key, any(), "[diameter_m, fraction_passing] numbers"));
      }
      try {
        out.validate();
      } catch (const InputError& e) {
        d.fail(key, e.what(), &n);
      }
      *g = out;
    }
  };
  std::visit(V{n, d, key, range, choices, may_be_empty}, r);
}

std::string render_line(const std::string& key, const std::string& value, const std::string& doc, const std::string& unit,
                        bool commented) {
  std::string s = key.empty() ? value : key + " = " + value;
  if (commented) s = "# " + s;
  if (s.size() < 30) s += std::string(30 - s.size(), ' ');
  else s += " ";
  s += "# " + doc;
  if (!unit.empty() && unit != "-") s += " [" + unit + "]";
  return s + "\n";
}

}  // namespace cp::schema
