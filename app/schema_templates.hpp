// Template definitions of app/schema.hpp (reading, documenting and rendering sections of any file kind).
#pragma once

namespace cp::schema {

template <class T> void read_table(const Section<T>& s, T& out, Document& d, const toml::table& t, const std::string& path) {
  for (auto&& [k, v] : t) {
    const std::string key(k.str());
    if (!find_row(s, key) && !find_child(s, key)) d.fail_unknown(path + "." + key, v, v.is_table());
  }
  for (const Row<T>& r : s.rows) {
    const toml::node* n = t.get(r.key);
    if (!n) continue;
    const std::string key = path + "." + r.key;
    d.mark(key, *n);
    const Ref ref = r.ref(out);
    read_value(ref, *n, d, key, r.range, r.choices, r.may_be_empty);
    double* const* v = std::get_if<double*>(&ref);
    if (v && r.plausible.bounded() && !r.plausible.contains(**v))
      d.warn(key, format_number(**v) + " " + r.unit + " is outside the plausible range " + r.plausible.text() + " " + r.unit +
                      " (a unit slip?)");
  }
  for (const Section<T>& c : s.children) {
    const toml::node* n = t.get(c.name);
    if (!n) continue;
    const std::string key = path + "." + c.name;
    d.mark(key, *n);
    if (c.read_array) {
      c.read_array(out, d, *n, key);
    } else {
      if (!n->is_table()) d.fail(key, "expected a table", n);
      read_table(c, out, d, *n->as_table(), key);
    }
  }
  if (s.check) s.check(out, d, path);
}

template <class T> void describe(const Section<T>& s, std::vector<KeyDoc>& out, const std::string& path) {
  if (s.doc_array) return s.doc_array(out, path);
  T defaults{};
  for (const Row<T>& r : s.rows) {
    const Ref ref = r.ref(defaults);
    std::string range = r.range.bounded() ? r.range.text() : "";
    if (!r.choices.empty()) {
      range.clear();
      for (const std::string& c : r.choices) range += (range.empty() ? "" : " | ") + c;
    }
    out.push_back({path + "." + r.key, type_name(ref, r.choices), r.unit, range,
                   r.shown_default.empty() ? format_value(ref) : r.shown_default, r.doc});
  }
  for (const Section<T>& c : s.children) describe(c, out, path + "." + c.name);
}

template <class F> std::vector<KeyDoc> describe(const FileKind<F>& k) {
  std::vector<KeyDoc> out;
  for (const Section<F>& s : k.sections) describe(s, out, s.name);
  return out;
}

template <class F> void read_file(const FileKind<F>& k, F& out, Document& d) {
  for (const KeyDoc& kd : describe(k)) d.known.push_back(kd.key);
  d.moved = k.moved;
  for (auto&& [name, v] : d.root()) {
    const std::string key(name.str());
    bool found = false;
    for (const Section<F>& s : k.sections) found |= s.name == key;
    if (!found) d.fail_unknown(key, v, v.is_table());
  }
  for (const Section<F>& s : k.sections) {
    const toml::node* n = d.root().get(s.name);
    if (!n) continue;
    d.mark(s.name, *n);
    if (s.read_array) {
      s.read_array(out, d, *n, s.name);
    } else {
      if (!n->is_table()) d.fail(s.name, "expected a table [" + s.name + "]", n);
      read_table(s, out, d, *n->as_table(), s.name);
    }
  }
  if (k.check) k.check(out, d);
}

// "key = value", padded, then "# doc [unit]".
std::string render_line(const std::string& key, const std::string& value, const std::string& doc, const std::string& unit,
                        bool commented);

template <class T> void render(const Section<T>& s, const T& v, std::string& out, const std::string& path, bool commented) {
  commented = commented || (s.shown && !s.shown(v));
  if (s.render_array) return s.render_array(v, out, path, commented);
  out += render_line("", "[" + path + "]", s.doc, "", commented);
  for (const Row<T>& r : s.rows)
    out += render_line(r.key, format_value(r.ref(const_cast<T&>(v))), r.doc, r.unit, commented || r.commented);
  for (const Section<T>& ch : s.children) {
    if (!ch.render_array) out += "\n";
    render(ch, v, out, path + "." + ch.name, commented);
  }
}

template <class T, class E>
Section<T> array_of(std::string name, std::string doc, Section<E> elem, std::function<std::vector<E>&(T&)> get, bool may_be_empty) {
  Section<T> s;
  s.name = name;
  s.doc = doc;
  s.read_array = [elem, get, may_be_empty](T& t, Document& d, const toml::node& n, const std::string& path) {
    const toml::array* a = n.as_array();
    if (!a || (!a->empty() && !a->is_array_of_tables()) || (a->empty() && !may_be_empty))
      d.fail(path, std::string("expected an array of tables") + (may_be_empty ? "" : " (at least one)"), &n);
    std::vector<E>& v = get(t);
    v.clear();
    for (size_t i = 0; i < a->size(); ++i) {
      E e{};
      const std::string p = path + "[" + std::to_string(i) + "]";
      d.mark(p, (*a)[i]);
      read_table(elem, e, d, *(*a)[i].as_table(), p);
      v.push_back(std::move(e));
    }
  };
  s.doc_array = [elem](std::vector<KeyDoc>& out, const std::string& path) { describe(elem, out, path + "[]"); };
  s.render_array = [elem, get, doc](const T& t, std::string& out, const std::string& path, bool commented) {
    const std::vector<E>& v = get(const_cast<T&>(t));
    const std::vector<E> example(1);
    const std::string c = commented || v.empty() ? "# " : "";
    for (const E& e : v.empty() ? example : v) {
      out += render_line("", "[[" + path + "]]", doc, "", !c.empty());
      for (const Row<E>& r : elem.rows)
        out += render_line(r.key, format_value(r.ref(const_cast<E&>(e))), r.doc, r.unit, !c.empty() || r.commented);
      for (const Section<E>& ch : elem.children) render(ch, e, out, path + "." + ch.name, !c.empty());
    }
  };
  return s;
}

template <class F> std::string render(const FileKind<F>& k, const F& v, const std::string& header) {
  std::string out = header;
  for (const Section<F>& s : k.sections) {
    out += "\n";
    render(s, v, out, s.name, false);
  }
  return out;
}

template <class F, class T> Section<F> lift(const Section<T>& s, std::function<T&(F&)> get) {
  Section<F> o;
  o.name = s.name;
  o.doc = s.doc;
  for (const Row<T>& r : s.rows) {
    const Bind<T> b = r.ref;
    o.rows.push_back(Row<F>{r.key, r.unit, r.range, r.doc, [b, get](F& f) { return b(get(f)); }, r.choices, r.plausible,
                            r.may_be_empty, r.commented, r.shown_default});
  }
  for (const Section<T>& c : s.children) o.children.push_back(lift<F, T>(c, get));
  if (s.check) o.check = [c = s.check, get](F& f, Document& d, const std::string& p) { c(get(f), d, p); };
  if (s.shown) o.shown = [sh = s.shown, get](const F& f) { return sh(get(const_cast<F&>(f))); };
  if (s.read_array)
    o.read_array = [ra = s.read_array, get](F& f, Document& d, const toml::node& n, const std::string& p) { ra(get(f), d, n, p); };
  o.doc_array = s.doc_array;
  if (s.render_array)
    o.render_array = [ra = s.render_array, get](const F& f, std::string& out, const std::string& p, bool c) {
      ra(get(const_cast<F&>(f)), out, p, c);
    };
  return o;
}

}  // namespace cp::schema
