// The input files' schema as data: one row per key (unit, range, default, doc, where it is stored), grouped in
// sections and file kinds. One strict reader reads every file kind from it, and the same rows give
// `crushprobe default-config`, docs/keys.md and "did you mean". Defaults are those of the plain specs the rows
// write into (Material{}, CrushParams{}, ...): the rows hold no default of their own.
// Errors: "FILE: line N: key 'a.b': what", one line, InputError; implausible values give warnings.
#pragma once
#include <toml++/toml.h>

#include <cmath>
#include <functional>
#include <map>
#include <string>
#include <variant>
#include <vector>

#include "solver/crushing/splits.hpp"
#include "solver/specimen.hpp"

namespace cp::schema {

// An interval of admissible values (numbers, counts, each element of a number list).
struct Range {
  double lo = -HUGE_VAL, hi = HUGE_VAL;
  bool lo_open = false, hi_open = false;
  bool cap = false;  // hi is a sanity bound far beyond any physical value (issue 15: G = 1e300 ran)
  bool contains(double v) const;
  bool bounded() const { return std::isfinite(lo) || std::isfinite(hi); }
  std::string text() const;  // "> 0", ">= 1", "in (0, 1]", "> 0, at most 1e13", "any"
  std::string violated_by(double v) const;  // what v breaks: text(), or "at most 1e13" for a cap
};
inline Range any() { return {}; }
inline Range capped(Range r, double hi) { return {r.lo, hi, r.lo_open, false, true}; }
inline Range gt(double lo) { return {lo, HUGE_VAL, true, false}; }
inline Range ge(double lo) { return {lo, HUGE_VAL, false, false}; }
inline Range between(double lo, double hi, bool lo_open = false, bool hi_open = false) { return {lo, hi, lo_open, hi_open}; }

// Where a key's value lives: a field of the plain spec its section fills.
using Ref = std::variant<double*, uint64_t*, int*, bool*, std::string*, std::vector<double>*, std::vector<std::string>*,
                         SplitOrientation*, Grading*>;
template <class T> using Bind = std::function<Ref(T&)>;
template <class T, class M> Bind<T> field(M T::*m) { return [m](T& t) -> Ref { return &(t.*m); }; }

template <class T> struct Row {
  std::string key;                 // within its section
  std::string unit;                // "Pa", "m", "1/s", "kg/m3", "deg", "steps", "-" (dimensionless), "" (none)
  Range range;                     // numbers, counts and each element of a number list
  std::string doc;                 // one line
  Bind<T> ref;
  std::vector<std::string> choices = {};  // strings and string lists: the admissible values
  Range plausible = {};            // numbers outside it are accepted with a warning (a unit slip?)
  bool may_be_empty = false;       // lists
  bool commented = false;          // templates show it commented out: set only when needed
  std::string shown_default = {};  // docs: the default in words where it is not a value
};

// One key as documented (docs/keys.md, tests): key with [] for arrays of tables.
struct KeyDoc {
  std::string key, type, unit, range, def, doc;
};

// The one form of every error and warning about a key: "FILE: line N: key 'k': what" ("FILE: key 'k': what"
// when the line is unknown, 0); the second looks the line up in the keys a file sets.
std::string key_message(const std::string& file, int line, const std::string& key, const std::string& what);
std::string key_message(const std::string& file, const std::map<std::string, int>& set, const std::string& key,
                        const std::string& what);

// One input file being read: its name, its tree, the keys it sets (with their lines) and its warnings.
class Document {
 public:
  // Parses TOML text; a syntax error, or a text with no key at all, is an InputError naming the file and line.
  static Document parse(const std::string& text, const std::string& name);
  // Reads a file: missing, unreadable, a directory or empty are InputErrors naming it.
  static Document load(const std::string& path, const std::string& what);

  const std::string& name() const { return name_; }
  const std::string& text() const { return text_; }
  const toml::table& root() const { return root_; }
  // "NAME: line N: key 'k': what" (line of k when the file sets k, else of `at`).
  [[noreturn]] void fail(const std::string& key, const std::string& what, const toml::node* at = nullptr) const;
  void warn(const std::string& key, const std::string& what);
  const std::vector<std::string>& warnings() const { return warnings_; }
  bool has(const std::string& key) const { return set_.count(key) > 0; }  // keys and tables, full paths
  int line(const std::string& key) const;
  void mark(const std::string& key, const toml::node& n);
  const std::map<std::string, int>& keys_set() const { return set_; }
  // Every key of the file kind (documented form, "state[].prepare.eta"), for "did you mean", and keys that moved.
  std::vector<std::string> known;
  std::map<std::string, std::string> moved;
  [[noreturn]] void fail_unknown(const std::string& key, const toml::node& at, bool section) const;

 private:
  std::string name_, text_;
  toml::table root_;
  std::map<std::string, int> set_;
  std::vector<std::string> warnings_;
};

// A section of a file: a table (or, with `array`, an array of tables) of rows, with nested sections.
template <class T> struct Section {
  std::string name;                // its key in the parent
  std::string doc;
  std::vector<Row<T>> rows;
  std::vector<Section<T>> children;
  std::function<void(T&, Document&, const std::string& path)> check = {};  // rules across keys, after reading
  std::function<bool(const T&)> shown = {};  // templates: the section is active for these values (else commented)
  // Arrays of tables (array_of()): read, documented and rendered through an element section.
  std::function<void(T&, Document&, const toml::node&, const std::string& path)> read_array = {};
  std::function<void(std::vector<KeyDoc>&, const std::string& path)> doc_array = {};
  std::function<void(const T&, std::string&, const std::string& path, bool commented)> render_array = {};
};

template <class F> struct FileKind {
  std::string name;  // "job", "campaign", "targets"
  std::string doc;
  std::vector<Section<F>> sections;
  std::function<void(F&, Document&)> check = {};  // rules across sections
  std::map<std::string, std::string> moved = {};  // documented key -> where it went (hint of the unknown-key error)
};

// ----------------------------------------------------------------------------------------------- values
std::string format_number(double v);  // shortest text that reads back to the same double, always a TOML float
std::string format_value(const Ref& r);
std::string type_name(const Ref& r, const std::vector<std::string>& choices);
void read_value(const Ref& r, const toml::node& n, Document& d, const std::string& key, const Range& range,
                const std::vector<std::string>& choices, bool may_be_empty);
std::string suggestion(const std::string& key, const std::vector<std::string>& known);  // "" or the nearest key

template <class T> const Row<T>* find_row(const Section<T>& s, const std::string& key) {
  for (const Row<T>& r : s.rows)
    if (r.key == key) return &r;
  return nullptr;
}
template <class T> const Section<T>* find_child(const Section<T>& s, const std::string& key) {
  for (const Section<T>& c : s.children)
    if (c.name == key) return &c;
  return nullptr;
}

// ----------------------------------------------------------------------------------------------- reading
template <class T> void read_table(const Section<T>& s, T& out, Document& d, const toml::table& t, const std::string& path);
// An array of tables `name` ([[name]] or name = [{...}, ...]) of elements E, stored in get(T&).
template <class T, class E>
Section<T> array_of(std::string name, std::string doc, Section<E> elem, std::function<std::vector<E>&(T&)> get,
                    bool may_be_empty = true);

template <class T> void describe(const Section<T>& s, std::vector<KeyDoc>& out, const std::string& path);
template <class F> std::vector<KeyDoc> describe(const FileKind<F>& k);
// Reads a whole file of kind k into `out` (which holds the defaults).
template <class F> void read_file(const FileKind<F>& k, F& out, Document& d);
// A template of the file kind with the values of `v`, every key with its unit and doc (default-config).
template <class F> std::string render(const FileKind<F>& k, const F& v, const std::string& header);
// A Section<T> seen from a file struct F that holds a T (a section shared by job and campaign files).
template <class F, class T> Section<F> lift(const Section<T>& s, std::function<T&(F&)> get);

}  // namespace cp::schema

#include "app/schema_templates.hpp"
