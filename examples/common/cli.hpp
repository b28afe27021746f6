// Command lines of the examples, on top of CLI11's CLI::App: each option declared in one line
// with its unit, default and valid range, all of which --help prints, e.g.
//
//   example::Cli cli("plume_surface", "The landing dust spray end to end");
//   cli.option("--seed", o.seed, "random seed");                              // an integer
//   cli.option("--diameter", o.diameter, "grain diameter", "m").range(1e-4, 5e-3);
//   cli.on_off("--contacts", o.contacts, "grain-grain contacts");            // --contacts on|off
//   cli.choice("--coupling", o.two_way, {{"one-way", false}, {"two-way", true}}, "gas-grain coupling");
//   cli.flag("--quick", o.quick, "a small plume and short stages");           // --quick
//   cli.path("--out", o.out, "prefix of the output files");
//   cli.option("primaries", n, "primary meteoroids sampled");                 // a positional
//   cli.parse(argc, argv);  // exits 0 after --help, 2 on an unknown option or a bad value
//
// Numbers are read whole (std::from_chars: "1e-3" is 0.001, "abc" or "3x" is refused, never
// read as 0) and checked against their range; a refused value is reported in the library's
// form, "regolith: invalid --diameter [m] = 0.01 (valid range: [1e-4, 0.005])", and thrown as
// regolith::invalid_argument by the option's callback. Defaults and ranges print as the
// shortest text that reads back to the same double (0.005, 1e-4; never 0.0050000000000000001).
// An option given twice takes its last value. Only the examples include this header: the
// library never depends on CLI11.
#pragma once

#include <CLI/CLI.hpp>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <limits>
#include <regolith/core/errors.hpp>
#include <string>
#include <string_view>
#include <system_error>
#include <type_traits>
#include <utility>
#include <vector>

namespace example {

/// The shortest decimal text that reads back to v, as the library's messages print numbers:
/// 0.005, 1e-4, 2.5e7, 36.
inline std::string number_text(double v) { return regolith::detail::format_value(v); }

template <class T>
std::string value_text(T v) {
  if constexpr (std::is_floating_point_v<T>)
    return number_text(static_cast<double>(v));
  else
    return std::to_string(v);
}

namespace detail {

/// A space that --help never breaks a line at (ASCII unit separator; printed as a space).
inline constexpr char nonbreaking = '\x1f';

template <class T>
inline constexpr bool is_number = std::is_arithmetic_v<T> && !std::is_same_v<T, bool>;

/// Reads the whole text as a T; false when it is not one. Integers also accept an integral
/// real ("1e4", "2000.0") inside the type's range.
template <class T>
bool read_number(std::string_view text, T& out) {
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  const char* first = text.data();
  const char* last = first + text.size();
  if (text.empty()) return false;
  if constexpr (std::is_floating_point_v<T>) {
    double v = 0;
    const auto [end, ec] = std::from_chars(first, last, v);
    if (ec != std::errc{} || end != last) return false;
    out = static_cast<T>(v);
    return true;
  } else {
    T v{};
    if (const auto [end, ec] = std::from_chars(first, last, v); ec == std::errc{} && end == last) {
      out = v;
      return true;
    }
    double d = 0;
    const auto [end, ec] = std::from_chars(first, last, d);
    if (ec != std::errc{} || end != last || d != std::floor(d)) return false;
    const double top = std::ldexp(1.0, std::numeric_limits<T>::digits);  // 2^63 for int64, 2^64 for uint64
    const double bottom = std::is_signed_v<T> ? -top : 0.0;
    if (!(d >= bottom && d < top)) return false;
    out = static_cast<T>(d);
    return true;
  }
}

}  // namespace detail

class Cli {
 public:
  /// One declared option: chain a range or a default text onto it. Ranges are checked when
  /// the option is given; the variable keeps its default (even a sentinel) when it is not.
  class Option {
   public:
    Option& range(double lo, double hi) { return bounds(Bounds::closed, lo, hi); }         ///< [lo, hi]
    Option& half_open(double lo, double hi) { return bounds(Bounds::half_open, lo, hi); }  ///< [lo, hi)
    Option& open(double lo, double hi) { return bounds(Bounds::open, lo, hi); }            ///< (lo, hi)
    Option& left_open(double lo, double hi) { return bounds(Bounds::left_open, lo, hi); }  ///< (lo, hi]
    Option& above(double b) { return bounds(Bounds::above, b, 0); }                        ///< > b
    Option& at_least(double b) { return bounds(Bounds::at_least, b, 0); }                  ///< >= b
    Option& positive() { return above(0); }
    Option& non_negative() { return at_least(0); }
    /// What --help shows as the default, when the variable's initial value is a sentinel.
    Option& default_text(std::string text) {
      default_ = std::move(text);
      return describe();
    }
    /// Refuses this option together with another (CLI11's excludes).
    Option& excludes(const Option& other) {
      raw_->excludes(other.raw_);
      return *this;
    }
    CLI::Option* raw() const { return raw_; }
    /// The name with its unit, as bad values name it: "--diameter [m]".
    std::string label() const { return unit_.empty() ? name_ : name_ + " [" + unit_ + "]"; }
    /// The valid range as text ("[1e-4, 0.005]", "> 0"); "" when any (finite) value goes.
    std::string range_text() const {
      const std::string lo = number_text(lo_), hi = number_text(hi_);
      switch (bounds_) {
        case Bounds::closed:
          return "[" + lo + ", " + hi + "]";
        case Bounds::half_open:
          return "[" + lo + ", " + hi + ")";
        case Bounds::open:
          return "(" + lo + ", " + hi + ")";
        case Bounds::left_open:
          return "(" + lo + ", " + hi + "]";
        case Bounds::above:
          return "> " + lo;
        case Bounds::at_least:
          return ">= " + lo;
        case Bounds::none:
          break;
      }
      return "";
    }

   private:
    friend class Cli;
    enum class Bounds { none, closed, half_open, open, left_open, above, at_least };
    enum class Kind { real, integer, text, flag, choice };

    Option(std::string name, std::string help, std::string unit, Kind kind)
        : name_(std::move(name)), help_(std::move(help)), unit_(std::move(unit)), kind_(kind) {}

    Option& bounds(Bounds b, double lo, double hi) {
      bounds_ = b, lo_ = lo, hi_ = hi;
      return describe();
    }
    bool inside(double v) const {
      switch (bounds_) {
        case Bounds::closed:
          return v >= lo_ && v <= hi_;
        case Bounds::half_open:
          return v >= lo_ && v < hi_;
        case Bounds::open:
          return v > lo_ && v < hi_;
        case Bounds::left_open:
          return v > lo_ && v <= hi_;
        case Bounds::above:
          return v > lo_ && std::isfinite(v);
        case Bounds::at_least:
          return v >= lo_ && std::isfinite(v);
        case Bounds::none:
          break;
      }
      return kind_ != Kind::real || std::isfinite(v);
    }
    /// "a number in [1e-4, 0.005]", "an integer > 0": what a text that is no number is told.
    std::string expected() const {
      const std::string r = range_text();
      if (r.empty()) return kind_ == Kind::real ? "a finite number" : unsigned_ ? "an integer >= 0" : "an integer";
      return (kind_ == Kind::real ? "a number" : "an integer") +
             std::string(r[0] == '[' || r[0] == '(' ? " in " : " ") + r;
    }
    [[noreturn]] void refuse_text(const std::string& text) const {
      regolith::fail("invalid " + label() + " = '" + text + "' (valid range: " + expected() + ")");
    }
    [[noreturn]] void refuse_value(const std::string& value, const std::string& range) const {
      regolith::fail("invalid " + label() + " = " + value + " (valid range: " + range + ")");
    }
    template <class T>
    T read(const std::string& text) const {
      T v{};
      if (!detail::read_number(text, v)) refuse_text(text);
      if (!inside(static_cast<double>(v))) {
        const std::string r = range_text();
        refuse_value(value_text(v), r.empty() ? "finite" : r);
      }
      return v;
    }
    /// The help line: "grain diameter [m] (default 0.001; range [1e-4, 0.005])".
    Option& describe() {
      std::string d = help_;
      if (!unit_.empty()) d += " [" + unit_ + "]";
      if (!choices_.empty()) d += "; one of " + choices_;
      std::vector<std::string> notes;
      if (!default_.empty()) notes.push_back("default " + default_);
      if (std::string r = range_text(); !r.empty()) {  // a range such as [0, 1048576] stays on one line
        std::replace(r.begin(), r.end(), ' ', detail::nonbreaking);
        notes.push_back("range " + r);
      }
      if (!notes.empty()) {
        d += " (" + notes[0];
        for (std::size_t k = 1; k < notes.size(); ++k) d += "; " + notes[k];
        d += ")";
      }
      raw_->description(d);
      return *this;
    }

    std::string name_, help_, unit_, default_, choices_;
    Kind kind_;
    bool unsigned_ = false;
    Bounds bounds_ = Bounds::none;
    double lo_ = 0, hi_ = 0;
    CLI::Option* raw_ = nullptr;
  };

  /// program: the executable's name; description: what it does, the first line of --help.
  Cli(std::string program, std::string description) : program_(program), app_(wrap(description), program) {
    app_.set_help_flag("-h,--help", "print every option with its unit, default and range, then exit");
  }
  Cli(const Cli&) = delete;
  Cli& operator=(const Cli&) = delete;

  /// A number (integer or real) with its unit ("" for none); a name without dashes is a
  /// positional argument.
  template <class T>
  requires detail::is_number<T> Option& option(std::string name, T& value, std::string help, std::string unit = "") {
    Option& o = declare(std::move(name), std::move(help), std::move(unit),
                        std::is_floating_point_v<T> ? Option::Kind::real : Option::Kind::integer);
    o.default_ = value_text(value);
    o.unsigned_ = std::is_unsigned_v<T>;
    o.raw_ = app_.add_option(
        o.name_,
        [&o, &value](const CLI::results_t& r) {
          value = o.template read<T>(r.back());
          return true;
        },
        "");
    o.raw_->type_name(std::is_floating_point_v<T> ? "NUM" : "INT");
    return finish(o);
  }

  /// A string (a label, a list, a dial's name).
  Option& option(std::string name, std::string& value, std::string help) { return text(name, value, help, "TEXT"); }

  /// A file or a prefix of output files.
  Option& path(std::string name, std::string& value, std::string help) { return text(name, value, help, "PATH"); }

  /// A plain flag: given, the variable is set to true.
  Option& flag(std::string name, bool& value, std::string help) {
    Option& o = declare(std::move(name), std::move(help), "", Option::Kind::flag);
    o.raw_ = app_.add_flag(o.name_, value, "");
    return finish(o);
  }

  /// One of named values: --coupling one-way|two-way sets a bool, an enum or a string.
  template <class T>
  Option& choice(std::string name, T& value, std::vector<std::pair<std::string, T>> choices, std::string help) {
    Option& o = declare(std::move(name), std::move(help), "", Option::Kind::choice);
    std::string names, listed;  // "one-way|two-way" for --help, "one-way, two-way" for errors
    for (const auto& [text, v] : choices) {
      names += (names.empty() ? "" : "|") + text;
      listed += (listed.empty() ? "" : ", ") + text;
      if (v == value && o.default_.empty()) o.default_ = text;
    }
    o.raw_ = app_.add_option(
        o.name_,
        [&o, &value, choices, listed](const CLI::results_t& r) {
          for (const auto& [text, v] : choices)
            if (text == r.back()) {
              value = v;
              return true;
            }
          regolith::fail("invalid " + o.label() + " = '" + r.back() + "' (valid values: " + listed + ")");
        },
        "");
    if (names.size() <= 30) {
      o.raw_->type_name(names);
    } else {  // a long list goes into the description: the option column stays narrow
      o.raw_->type_name("NAME");
      o.choices_ = listed;
    }
    return finish(o);
  }

  /// A string that must be one of a list (the default: the variable's initial value).
  Option& choice(std::string name, std::string& value, const std::vector<std::string>& choices, std::string help) {
    std::vector<std::pair<std::string, std::string>> same;
    for (const auto& c : choices) same.emplace_back(c, c);
    return choice<std::string>(std::move(name), value, std::move(same), std::move(help));
  }

  /// --name on|off.
  Option& on_off(std::string name, bool& value, std::string help) {
    return choice<bool>(std::move(name), value, {{"on", true}, {"off", false}}, std::move(help));
  }

  /// Text printed after the options (outputs, exit codes, examples of use).
  void footer(const std::string& text) { app_.footer(wrap(text)); }

  /// Whether the option was on the command line (after parse).
  bool given(const std::string& name) const { return app_.count(name) > 0; }

  CLI::App& app() { return app_; }

  /// Parses the command line. --help prints every option and exits 0; an unknown option, a
  /// missing value or a refused value is printed to stderr and exits 2.
  void parse(int argc, const char* const* argv) {
    std::size_t width = std::string_view("-h,--help").size();
    for (const Option& o : options_) width = std::max(width, o.name_.size() + 1 + o.raw_->get_type_name().size());
    const std::size_t column = std::min<std::size_t>(width + 4, 40);
    app_.get_formatter()->column_width(column);
    for (const Option& o : options_) o.raw_->description(wrap(o.raw_->get_description(), 100 - column));
    try {
      app_.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
      std::exit(app_.exit(e));
    } catch (const CLI::ExtrasError&) {
      std::vector<std::string> unknown, extra;  // "--bogus": an option; "4": an argument too many
      for (const auto& a : app_.remaining(false)) (!a.empty() && a[0] == '-' ? unknown : extra).push_back(a);
      const auto listed = [](const char* one, const char* many, const std::vector<std::string>& items) {
        std::string s = items.size() == 1 ? one : many;
        for (const auto& a : items) s += " " + a;
        return s;
      };
      std::string message;
      if (!unknown.empty()) message = listed("unknown option", "unknown options", unknown);
      if (!extra.empty())
        message += (message.empty() ? "" : "; ") + listed("unexpected argument", "unexpected arguments", extra);
      fail_usage(message);
    } catch (const CLI::ArgumentMismatch& e) {  // "--dt: 1 required NUM missing"
      const std::string what = e.what(), name = what.substr(0, what.find(':'));
      for (const Option& o : options_)
        if (o.name_ == name && what.find(" missing") != std::string::npos)
          fail_usage(name + " needs a value (" + o.raw_->get_type_name() + ")");
      fail_usage(what);
    } catch (const CLI::ParseError& e) {
      fail_usage(e.what());
    } catch (const regolith::invalid_argument& e) {
      std::fprintf(stderr, "%s\n", e.what());
      std::exit(2);
    }
  }

 private:
  Option& declare(std::string name, std::string help, std::string unit, Option::Kind kind) {
    options_.push_back(Option(std::move(name), std::move(help), std::move(unit), kind));
    return options_.back();
  }
  Option& finish(Option& o) {
    o.raw_->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
    return o.describe();
  }
  Option& text(std::string& name, std::string& value, std::string& help, const char* type) {
    Option& o = declare(std::move(name), std::move(help), "", Option::Kind::text);
    o.default_ = value;
    o.raw_ = app_.add_option(
        o.name_,
        [&value](const CLI::results_t& r) {
          value = r.back();
          return true;
        },
        "");
    o.raw_->type_name(type);
    return finish(o);
  }
  /// Breaks text into lines of at most `columns` characters at spaces (CLI11 prints it as
  /// given, indenting an option's further lines to its description column).
  static std::string wrap(const std::string& text, std::size_t columns = 96) {
    std::string out, line, word;
    const auto flush_word = [&] {
      if (word.empty()) return;
      if (!line.empty() && line.size() + 1 + word.size() > columns) out += line + "\n", line.clear();
      line += (line.empty() ? "" : " ") + word;
      word.clear();
    };
    for (const char c : text) {
      if (c == ' ' || c == '\n') {
        flush_word();
        if (c == '\n') out += line + "\n", line.clear();
      } else {
        word += c == detail::nonbreaking ? ' ' : c;
      }
    }
    flush_word();
    return out + line;
  }
  [[noreturn]] void fail_usage(const std::string& message) const {
    std::fprintf(stderr, "regolith: %s (%s --help lists every option)\n", message.c_str(), program_.c_str());
    std::exit(2);
  }

  std::string program_;
  CLI::App app_;
  std::deque<Option> options_;  // a deque: the callbacks hold references to its elements
};

}  // namespace example
