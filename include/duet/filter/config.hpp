#pragma once

/// @file
/// @brief duet::read_filter_config: filters, joint limits and exclusions from a TOML file (the
/// thesis's "configuration file", 5.2). Optional: needs toml++ (Debian's libtomlplusplus-dev);
/// link `duet::config`. The rest of duet does not include this header.

#include <duet/core/error.hpp>
#include <duet/filter/filter.hpp>
#include <duet/filter/anticipation.hpp>
#include <duet/filter/arcs.hpp>
#include <duet/filter/denoise.hpp>
#include <duet/filter/emotions.hpp>
#include <duet/filter/exaggeration.hpp>
#include <duet/filter/joint_limits.hpp>
#include <duet/filter/smoothing.hpp>
#include <duet/filter/spline.hpp>
#include <duet/robot/joint_map.hpp>

#include <toml++/toml.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace duet {

/// @brief What a filter configuration file sets up: the skeleton and the three filter chains.
/// Hand the chains to duet::InteractionModel::learn as
/// `ModelFilters{config.trajectory, config.posture, config.frame}`.
/// @ingroup filters
struct FilterConfig {
  JointMap body;                   ///< the skeleton, its limits, roles and exclusions (`[body]`)
  AnyTrajectoryFilter trajectory;  ///< the `[[trajectory]]` filters, in file order
  AnyPostureFilter posture;        ///< the `[[posture]]` filters, in file order
  AnyFrameFilter frame;            ///< the `[[frame]]` filters, in file order
};

namespace detail {

/// Reads one TOML table of a filter configuration: typed look-ups that throw FormatError
/// naming the source, line, column and dotted key, and a check that no key is unknown.
class ConfigTable {
 public:
  ConfigTable(const toml::table& table, std::string path, const std::string& source)
      : table_(table), path_(std::move(path)), source_(source) {}

  [[nodiscard]] const toml::table& table() const noexcept { return table_; }
  [[nodiscard]] const std::string& source() const noexcept { return source_; }
  [[nodiscard]] std::string key_path(std::string_view key) const {
    return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
  }

  [[noreturn]] void fail(const toml::source_region& where, std::string_view key,
                         const std::string& what) const {
    throw FormatError(message("read_filter_config: ", source_, " line ", where.begin.line,
                              ", column ", where.begin.column, ": key \"", key_path(key), "\" ",
                              what));
  }
  [[noreturn]] void fail_here(const std::string& what) const {
    throw FormatError(message("read_filter_config: ", source_, " line ",
                              table_.source().begin.line, ", column ",
                              table_.source().begin.column, ": table \"", path_, "\" ", what));
  }

  [[nodiscard]] const toml::node* find(std::string_view key) {
    used_.insert(std::string(key));
    return table_.get(key);
  }

  /// A number (integer or float), or `fallback` if absent; `check` names the accepted range.
  template <class Check>
  double number(std::string_view key, double fallback, Check check, const char* expected) {
    const toml::node* n = find(key);
    if (n == nullptr) return fallback;
    double v = 0.0;
    if (const auto* i = n->as_integer())
      v = static_cast<double>(i->get());
    else if (const auto* f = n->as_floating_point())
      v = f->get();
    else
      fail(n->source(), key, message("is a ", type_name(*n), " (expected a number)"));
    if (std::isnan(v) || !check(v))
      fail(n->source(), key, message("is ", v, " (expected ", expected, ")"));
    return v;
  }
  double number(std::string_view key, double fallback) {
    return number(key, fallback, [](double) { return true; }, "a number");
  }

  /// A whole number, or `fallback` if absent.
  std::int64_t integer(std::string_view key, std::int64_t fallback, std::int64_t lowest) {
    const toml::node* n = find(key);
    if (n == nullptr) return fallback;
    const auto* i = n->as_integer();
    if (i == nullptr)
      fail(n->source(), key, message("is a ", type_name(*n), " (expected an integer)"));
    if (i->get() < lowest)
      fail(n->source(), key, message("is ", i->get(), " (expected at least ", lowest, ")"));
    return i->get();
  }

  /// A boolean, or `fallback` if absent.
  bool boolean(std::string_view key, bool fallback) {
    const toml::node* n = find(key);
    if (n == nullptr) return fallback;
    const auto* b = n->as_boolean();
    if (b == nullptr)
      fail(n->source(), key, message("is a ", type_name(*n), " (expected true or false)"));
    return b->get();
  }

  /// A string, or nothing if absent.
  std::optional<std::string> string(std::string_view key) {
    const toml::node* n = find(key);
    if (n == nullptr) return std::nullopt;
    const auto* s = n->as_string();
    if (s == nullptr)
      fail(n->source(), key, message("is a ", type_name(*n), " (expected a string)"));
    return s->get();
  }

  /// An array of strings with each element's source, or empty if absent.
  std::vector<std::pair<std::string, toml::source_region>> strings(std::string_view key) {
    std::vector<std::pair<std::string, toml::source_region>> out;
    const toml::node* n = find(key);
    if (n == nullptr) return out;
    const auto* a = n->as_array();
    if (a == nullptr)
      fail(n->source(), key, message("is a ", type_name(*n), " (expected an array of strings)"));
    for (const toml::node& e : *a) {
      const auto* s = e.as_string();
      if (s == nullptr)
        fail(e.source(), key,
             message("holds a ", type_name(e), " (expected an array of strings)"));
      out.emplace_back(s->get(), e.source());
    }
    return out;
  }

  /// The roles named by the array at `key`, or `fallback` if absent.
  std::vector<Role> roles(std::string_view key, std::vector<Role> fallback) {
    if (table_.get(key) == nullptr) {
      used_.insert(std::string(key));
      return fallback;
    }
    std::vector<Role> out;
    for (const auto& [name, where] : strings(key)) {
      const std::optional<Role> r = role_from_name(name);
      if (!r) fail(where, key, message("names the unknown role \"", name, "\"", role_hint()));
      out.push_back(*r);
    }
    return out;
  }

  /// A sub-table, or nothing if absent.
  std::optional<ConfigTable> subtable(std::string_view key) {
    const toml::node* n = find(key);
    if (n == nullptr) return std::nullopt;
    const auto* t = n->as_table();
    if (t == nullptr) fail(n->source(), key, message("is a ", type_name(*n), " (expected a table)"));
    return ConfigTable(*t, key_path(key), source_);
  }

  /// Throws for the first key that no look-up asked for (a misspelt or unknown setting).
  void require_all_used() const {
    for (const auto& [k, v] : table_)
      if (!used_.contains(std::string(k.str())))
        fail(v.source(), k.str(), "is not a setting here (misspelt?)");
  }

  [[nodiscard]] static std::string_view type_name(const toml::node& n) {
    switch (n.type()) {
      case toml::node_type::table: return "table";
      case toml::node_type::array: return "array";
      case toml::node_type::string: return "string";
      case toml::node_type::integer: return "integer";
      case toml::node_type::floating_point: return "floating-point number";
      case toml::node_type::boolean: return "boolean";
      case toml::node_type::date: return "date";
      case toml::node_type::time: return "time";
      case toml::node_type::date_time: return "date-time";
      default: return "value";
    }
  }

 private:
  static std::string role_hint() {
    std::string hint = " (expected one of:";
    for (std::string_view n : role_names) hint += message(" ", n);
    return hint + ")";
  }

  const toml::table& table_;
  std::string path_;
  const std::string& source_;
  std::set<std::string> used_;
};

inline double positive_number(ConfigTable& t, std::string_view key, double fallback) {
  return t.number(key, fallback, [](double v) { return std::isfinite(v) && v > 0.0; },
                  "a number > 0");
}
inline double non_negative_number(ConfigTable& t, std::string_view key, double fallback) {
  return t.number(key, fallback, [](double v) { return std::isfinite(v) && v >= 0.0; },
                  "a number >= 0");
}
inline double finite_number(ConfigTable& t, std::string_view key, double fallback) {
  return t.number(key, fallback, [](double v) { return std::isfinite(v); }, "a finite number");
}
/// A spline penalty: λ ≥ 0, or negative for the GCV choice; never +∞ (NaN is refused too).
inline double penalty_number(ConfigTable& t, std::string_view key, double fallback) {
  return t.number(key, fallback,
                  [](double v) { return v != std::numeric_limits<double>::infinity(); },
                  "a finite number; negative = by GCV");
}

/// The `[body]` table: a preset or channel names, limits, role bindings, exclusions.
inline JointMap read_body(ConfigTable& file) {
  std::optional<ConfigTable> t = file.subtable("body");
  if (!t) return nao_joint_map();
  JointMap body;
  const toml::node* preset_node = t->table().get("preset");
  const std::optional<std::string> preset = t->string("preset");
  const auto channels = t->strings("channels");
  if (preset && !channels.empty())
    t->fail(preset_node->source(), "preset",
            "is given together with \"channels\" (expected one of them)");
  if (preset) {
    if (*preset == "nao")
      body = nao_joint_map();
    else if (*preset == "kinect")
      body = kinect_joint_map();
    else
      t->fail(preset_node->source(), "preset",
              message("is \"", *preset, "\" (expected \"nao\" or \"kinect\")"));
  } else if (!channels.empty()) {
    std::vector<std::string> names;
    for (const auto& [name, where] : channels) {
      for (const std::string& earlier : names)
        if (earlier == name)
          t->fail(where, "channels", message("names \"", name, "\" twice (expected unique names)"));
      names.push_back(name);
    }
    body = JointMap(std::move(names));
  } else {
    body = nao_joint_map();
  }

  const auto channel_of = [&](ConfigTable& table, std::string_view key, const std::string& name,
                              const toml::source_region& where) {
    const Index c = body.channel_index(name);
    if (c < 0)
      table.fail(where, key, message("names the unknown channel \"", name, "\""));
    return c;
  };

  if (std::optional<ConfigTable> limits = t->subtable("limits")) {
    for (const auto& [key, node] : limits->table()) {
      const std::string name(key.str());
      const Index c = channel_of(*limits, name, name, node.source());
      std::optional<ConfigTable> one = limits->subtable(name);
      ChannelLimit l = body.limit(c);
      l.lower = finite_number(*one, "lower", l.lower);
      l.upper = finite_number(*one, "upper", l.upper);
      l.max_velocity = positive_number(*one, "max_velocity", l.max_velocity);
      one->require_all_used();
      if (l.lower > l.upper)
        limits->fail(node.source(), name,
                     message("has lower limit ", l.lower, " above upper limit ", l.upper,
                             " (expected lower <= upper)"));
      body.set_limit(c, l);
    }
  }

  if (std::optional<ConfigTable> roles = t->subtable("roles")) {
    for (const auto& [key, node] : roles->table()) {
      const std::string name(key.str());
      const std::optional<Role> role = role_from_name(name);
      (void)roles->find(name);
      if (!role)
        roles->fail(node.source(), name, message("is not a role (expected a role name, e.g. head_pitch)"));
      body.unbind(*role);
      // A binding is "Channel" or "-Channel" (sign -1); a role may list several.
      const auto bind_one = [&](const toml::node& e) {
        const auto* s = e.as_string();
        if (s == nullptr)
          roles->fail(e.source(), name,
                      message("holds a ", ConfigTable::type_name(e),
                              " (expected a channel name, \"-\" before it for sign -1)"));
        std::string channel = s->get();
        double sign = 1.0;
        if (!channel.empty() && channel.front() == '-') {
          sign = -1.0;
          channel.erase(0, 1);
        }
        body.bind(*role, channel_of(*roles, name, channel, e.source()), sign);
      };
      if (const auto* a = node.as_array())
        for (const toml::node& e : *a) bind_one(e);
      else
        bind_one(node);
    }
  }

  for (const auto& [name, where] : t->strings("exclude")) {
    const std::optional<Role> role = role_from_name(name);
    const Index c = body.channel_index(name);
    if (c >= 0)
      body.exclude(c);
    else if (role)
      body.exclude(*role);
    else
      t->fail(where, "exclude", message("names \"", name, "\", neither a channel nor a role"));
  }
  t->require_all_used();
  return body;
}

/// A frame filter from its `[[frame]]` table.
inline AnyFrameFilter read_frame_filter(ConfigTable& t, const std::string& type,
                                        const toml::source_region& where, const JointMap& body) {
  if (type == "joint_limits") {
    JointLimits::Params p;
    p.body = body;
    p.frame_period = non_negative_number(t, "frame_period", p.frame_period);
    p.velocity_scale = positive_number(t, "velocity_scale", p.velocity_scale);
    t.require_all_used();
    return JointLimits(p);
  }
  if (type == "moving_mean") {
    MovingMean::Params p;
    p.window = static_cast<Index>(t.integer("window", p.window, 1));
    t.require_all_used();
    return MovingMean(p);
  }
  if (type == "one_euro") {
    OneEuro::Params p;
    p.rate_hz = positive_number(t, "rate_hz", p.rate_hz);
    p.min_cutoff_hz = positive_number(t, "min_cutoff_hz", p.min_cutoff_hz);
    p.beta = non_negative_number(t, "beta", p.beta);
    p.derivative_cutoff_hz = positive_number(t, "derivative_cutoff_hz", p.derivative_cutoff_hz);
    t.require_all_used();
    return OneEuro(p);
  }
  t.fail(where, "type",
         message("is \"", type, "\" (expected a frame filter: joint_limits, moving_mean, one_euro)"));
}

/// A posture filter from its `[[posture]]` table.
inline AnyPostureFilter read_posture_filter(ConfigTable& t, const std::string& type,
                                            const toml::source_region& where) {
  if (type == "exaggeration") {
    Exaggeration::Params p;
    p.factor = positive_number(t, "factor", p.factor);
    t.require_all_used();
    return Exaggeration(p);
  }
  t.fail(where, "type", message("is \"", type, "\" (expected a posture filter: exaggeration)"));
}

/// The spline settings of a filter table: `spline` (the kind's name), `lambda`,
/// `start_slope`, `end_slope`.
inline SplineParams read_spline(ConfigTable& t, SplineParams p) {
  const toml::node* kind_node = t.table().get("spline");
  if (const std::optional<std::string> kind = t.string("spline")) {
    constexpr std::pair<std::string_view, SplineKind> kinds[] = {
        {"natural", SplineKind::Natural},  {"clamped", SplineKind::Clamped},
        {"not_a_knot", SplineKind::NotAKnot}, {"akima", SplineKind::Akima},
        {"catmull_rom", SplineKind::CatmullRom}, {"penalized", SplineKind::Penalized}};
    bool found = false;
    for (const auto& [name, value] : kinds)
      if (*kind == name) {
        p.kind = value;
        found = true;
      }
    if (!found)
      t.fail(kind_node->source(), "spline",
             message("is \"", *kind, "\" (expected natural, clamped, not_a_knot, akima, "
                     "catmull_rom or penalized)"));
  }
  p.lambda = penalty_number(t, "lambda", p.lambda);
  p.start_slope = finite_number(t, "start_slope", p.start_slope);
  p.end_slope = finite_number(t, "end_slope", p.end_slope);
  return p;
}

/// A trajectory filter from its `[[trajectory]]` table.
inline AnyTrajectoryFilter read_trajectory_filter(ConfigTable& t, const std::string& type,
                                                  const toml::source_region& where,
                                                  const JointMap& body) {
  const auto done = [&t](auto filter) {
    t.require_all_used();
    return AnyTrajectoryFilter(std::move(filter));
  };
  if (type == "denoise") {
    Denoise::Params p;
    p.body = body;
    p.lambda = penalty_number(t, "lambda", p.lambda);
    return done(Denoise(p));
  }
  if (type == "arcs") {
    Arcs::Params p;
    p.body = body;
    p.spline = read_spline(t, p.spline);
    p.peaks.endpoints = t.boolean("endpoints", p.peaks.endpoints);
    p.peaks.turning_points = t.boolean("turning_points", p.peaks.turning_points);
    p.peaks.min_prominence = non_negative_number(t, "min_prominence", p.peaks.min_prominence);
    return done(Arcs(p));
  }
  if (type == "anticipation") {
    Anticipation::Params p;
    p.body = body;
    p.search_seconds = positive_number(t, "search_seconds", p.search_seconds);
    p.amount = non_negative_number(t, "amount", p.amount);
    p.back_fraction = t.number("back_fraction", p.back_fraction,
                               [](double v) { return v > 0.0 && v < 1.0; }, "in (0, 1)");
    p.key_fraction = t.number("key_fraction", p.key_fraction,
                              [](double v) { return v > 0.0 && v <= 1.0; }, "in (0, 1]");
    return done(Anticipation(p));
  }
  if (type == "sadness") {
    Sadness::Params p;
    p.body = body;
    p.head_pitch_offset = non_negative_number(t, "head_pitch_offset", p.head_pitch_offset);
    p.max_head_pitch = finite_number(t, "max_head_pitch", p.max_head_pitch);
    p.head_sway_amplitude = non_negative_number(t, "head_sway_amplitude", p.head_sway_amplitude);
    p.head_sway_min_period = positive_number(t, "head_sway_min_period", p.head_sway_min_period);
    p.head_sway_max_period = positive_number(t, "head_sway_max_period", p.head_sway_max_period);
    p.torso_pitch_offset = non_negative_number(t, "torso_pitch_offset", p.torso_pitch_offset);
    p.shoulder_pitch_offset =
        non_negative_number(t, "shoulder_pitch_offset", p.shoulder_pitch_offset);
    p.smooth = t.boolean("smooth", p.smooth);
    p.smoothing_lambda = penalty_number(t, "smoothing_lambda", p.smoothing_lambda);
    p.min_prominence = non_negative_number(t, "min_prominence", p.min_prominence);
    p.max_knot_gap = non_negative_number(t, "max_knot_gap", p.max_knot_gap);
    p.seed = static_cast<std::uint64_t>(t.integer("seed", static_cast<std::int64_t>(p.seed), 0));
    return done(Sadness(p));
  }
  if (type == "happiness") {
    Happiness::Params p;
    p.body = body;
    p.head_lambda = penalty_number(t, "head_lambda", p.head_lambda);
    p.head_pitch_target = finite_number(t, "head_pitch_target", p.head_pitch_target);
    p.head_pitch_weight = t.number("head_pitch_weight", p.head_pitch_weight,
                                   [](double v) { return v >= 0.0 && v <= 1.0; }, "in [0, 1]");
    p.head_pitch_range = non_negative_number(t, "head_pitch_range", p.head_pitch_range);
    p.straighten = t.number("straighten", p.straighten,
                            [](double v) { return v >= 0.0 && v <= 1.0; }, "in [0, 1]");
    p.shoulder_roll_offset = non_negative_number(t, "shoulder_roll_offset", p.shoulder_roll_offset);
    p.smooth = t.boolean("smooth", p.smooth);
    p.smoothing_lambda = penalty_number(t, "smoothing_lambda", p.smoothing_lambda);
    p.min_prominence = non_negative_number(t, "min_prominence", p.min_prominence);
    p.max_knot_gap = non_negative_number(t, "max_knot_gap", p.max_knot_gap);
    return done(Happiness(p));
  }
  if (type == "anger") {
    Anger::Params p;
    p.body = body;
    p.factor = t.number("factor", p.factor, [](double v) { return std::isfinite(v) && v >= 1.0; },
                        "a number >= 1");
    p.trend_seconds = positive_number(t, "trend_seconds", p.trend_seconds);
    p.max_gain = positive_number(t, "max_gain", p.max_gain);
    p.planted = t.roles("planted", p.planted);
    p.head_raise = non_negative_number(t, "head_raise", p.head_raise);
    p.head_pitch_bound = finite_number(t, "head_pitch_bound", p.head_pitch_bound);
    p.shoulder_roll_offset = non_negative_number(t, "shoulder_roll_offset", p.shoulder_roll_offset);
    return done(Anger(p));
  }
  t.fail(where, "type",
         message("is \"", type, "\" (expected a trajectory filter: denoise, arcs, anticipation, "
                 "happiness, sadness or anger)"));
}

/// Walks one of the arrays of filter tables, calling `add(table, type, where)` for each.
template <class Add>
void for_each_filter(ConfigTable& file, std::string_view key, Add add) {
  const toml::node* n = file.find(key);
  if (n == nullptr) return;
  const toml::array* a = n->as_array();
  if (a == nullptr || !a->is_array_of_tables())
    file.fail(n->source(), key,
              message("is a ", ConfigTable::type_name(*n), " (expected [[", key, "]] tables)"));
  std::size_t i = 0;
  for (const toml::node& e : *a) {
    ConfigTable t(*e.as_table(), message(key, "[", i++, "]"), file.source());
    const toml::node* type_node = t.table().get("type");
    const std::optional<std::string> type = t.string("type");
    if (!type) t.fail_here("has no \"type\" (expected the filter's name)");
    try {
      add(t, *type, type_node->source());
    } catch (const InvalidArgument& invalid) {  // a check across settings, by the filter
      t.fail_here(message("is not a valid ", *type, " filter: ", invalid.what()));
    }
  }
}

/// The `[[trajectory]]`, `[[posture]]` and `[[frame]]` arrays, each composed in file order.
inline void read_filters(ConfigTable& file, FilterConfig& config) {
  bool any = false;
  for_each_filter(file, "trajectory", [&](ConfigTable& t, const std::string& type,
                                          const toml::source_region& where) {
    AnyTrajectoryFilter f = read_trajectory_filter(t, type, where, config.body);
    config.trajectory = any ? AnyTrajectoryFilter(std::move(config.trajectory) | std::move(f))
                            : std::move(f);
    any = true;
  });
  any = false;
  for_each_filter(file, "posture", [&](ConfigTable& t, const std::string& type,
                                       const toml::source_region& where) {
    AnyPostureFilter f = read_posture_filter(t, type, where);
    config.posture =
        any ? AnyPostureFilter(std::move(config.posture) | std::move(f)) : std::move(f);
    any = true;
  });
  any = false;
  for_each_filter(file, "frame", [&](ConfigTable& t, const std::string& type,
                                     const toml::source_region& where) {
    AnyFrameFilter f = read_frame_filter(t, type, where, config.body);
    config.frame = any ? AnyFrameFilter(std::move(config.frame) | std::move(f)) : std::move(f);
    any = true;
  });
}

}  // namespace detail

/// @brief Reads a filter configuration from TOML text.
///
/// The format (every key optional; unknown keys are errors, so a misspelt setting never goes
/// unnoticed):
/// @code{.toml}
/// [body]
/// preset = "nao"                 # or "kinect", or channels = ["a", "b", ...]
/// exclude = ["HeadYaw", "left_hand"]   # channel names or role names
/// [body.limits.HeadPitch]        # per channel: lower, upper, max_velocity
/// lower = -0.5
/// upper = 0.3
/// [body.roles]                   # rebinds a role: a channel, "-Channel" for sign -1, or a list
/// torso_pitch = ["-LHipPitch", "-RHipPitch"]
///
/// [[trajectory]]                 # trajectory filters, run in file order
/// type = "sadness"
/// gaze_offset = 0.3
/// [[posture]]                    # posture filters
/// type = "exaggeration"
/// factor = 1.5
/// [[frame]]                      # frame filters, run in every Session::step
/// type = "joint_limits"
/// frame_period = 0.05
/// @endcode
/// Every filter's `body` is the file's `[body]`. The filter types and their keys are listed
/// on the @ref page_filter_config page.
/// @param text the TOML text
/// @param source the name errors give for the text (a file name)
/// @return the configuration
/// @throws duet::FormatError for a syntax error, an unknown key, filter type, role or channel,
///         a value of the wrong type or out of range, or limits with lower > upper; the message
///         names the source, the line and column, and the dotted key
/// @ingroup filters
inline FilterConfig parse_filter_config(std::string_view text,
                                        std::string_view source = "filter configuration") {
  const std::string name(source);
  toml::table root;
  try {
    root = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    throw FormatError(detail::message("read_filter_config: ", name, " line ",
                                      e.source().begin.line, ", column ",
                                      e.source().begin.column, ": ", e.description()));
  }
  detail::ConfigTable file(root, "", name);
  FilterConfig config;
  config.body = detail::read_body(file);
  detail::read_filters(file, config);
  file.require_all_used();
  return config;
}

/// @brief Reads a filter configuration file.
/// @param path the TOML file
/// @return the configuration
/// @throws duet::FormatError as parse_filter_config, or if the file cannot be read
/// @ingroup filters
inline FilterConfig read_filter_config(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  detail::require<FormatError>(static_cast<bool>(in), "read_filter_config", "cannot open \"",
                               path.string(), "\"");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_filter_config(text.str(), path.string());
}

}  // namespace duet
