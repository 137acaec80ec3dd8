// Request parsing: every field's presence, type and range is checked, each failure names the field
// (its JSON path) and says what was found and what was expected.

#include "signcom/ipc/protocol.h"

#include <cmath>
#include <limits>
#include <utility>

#include <nlohmann/json.hpp>

#include "json_reader.h"

namespace signcom::ipc {
namespace {

using json = nlohmann::json;

constexpr std::array<std::string_view, kEventKindCount> kEventNames = {
    "accepted", "sign-start", "sign-end", "utterance-done", "underrun", "error", "overflow"};
constexpr std::array<std::string_view, 4> kPropertyNames = {"speed", "camera", "idle", "gaze"};
constexpr std::size_t kMaxCameraBytes = 64;
constexpr std::size_t kMaxLocationNameBytes = 64;

// A short, printable description of a value for error messages.
std::string describe(const json& v) {
  std::string kind;
  switch (v.type()) {
    case json::value_t::null:
      return "null";
    case json::value_t::boolean:
      kind = "a boolean";
      break;
    case json::value_t::number_integer:
    case json::value_t::number_unsigned:
    case json::value_t::number_float:
      kind = "a number";
      break;
    case json::value_t::string:
      kind = "a string";
      break;
    case json::value_t::array:
      return "an array of " + std::to_string(v.size()) + " items";
    case json::value_t::object:
      return "an object";
    default:
      return "a value";
  }
  std::string text = v.dump(-1, ' ', false, json::error_handler_t::replace);
  if (text.size() > 40) text = text.substr(0, 37) + "...";
  return kind + " (" + text + ")";
}

// Thrown nowhere: parse steps return this on failure.
using Step = std::expected<void, Error>;

std::unexpected<Error> field_error(std::string_view path, std::string message,
                                   ErrorCode code = ErrorCode::bad_value) {
  return std::unexpected<Error>(Error{code, std::string(path), std::move(message)});
}

std::unexpected<Error> wrong_type(std::string_view path, std::string_view expected, const json& found) {
  return field_error(path, "expected " + std::string(expected) + ", found " + describe(found));
}

// Refuses members of `object` other than `allowed` (typos would otherwise be silently ignored).
Step only_fields(const json& object, std::string_view path, std::initializer_list<std::string_view> allowed) {
  for (auto it = object.begin(); it != object.end(); ++it) {
    bool known = false;
    for (auto a : allowed) known = known || it.key() == a;
    if (!known) {
      std::string list;
      for (auto a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
      std::string where = path.empty() ? it.key() : std::string(path) + "." + it.key();
      return field_error(where, "unknown field \"" + it.key() + "\"; expected one of: " + list);
    }
  }
  return {};
}

std::expected<bool, Error> get_bool(const json& v, std::string_view path) {
  if (!v.is_boolean()) return wrong_type(path, "true or false", v);
  return v.get<bool>();
}

std::expected<double, Error> get_number(const json& v, std::string_view path, double lo, double hi) {
  if (!v.is_number()) return wrong_type(path, "a number", v);
  const double d = v.get<double>();
  if (!std::isfinite(d) || d < lo || d > hi) {
    return field_error(path, "expected a number in [" + json(lo).dump() + ", " + json(hi).dump() +
                                 "], found " + describe(v));
  }
  return d;
}

std::expected<std::uint64_t, Error> get_uint(const json& v, std::string_view path, std::uint64_t lo,
                                             std::uint64_t hi) {
  const std::string range = "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  if (v.is_number_unsigned()) {
    const auto u = v.get<std::uint64_t>();
    if (u >= lo && u <= hi) return u;
  } else if (v.is_number_integer()) {
    const auto i = v.get<std::int64_t>();
    if (i >= 0 && static_cast<std::uint64_t>(i) >= lo && static_cast<std::uint64_t>(i) <= hi) {
      return static_cast<std::uint64_t>(i);
    }
  }
  return wrong_type(path, range, v);
}

// A printable name: 1..max bytes, no control characters (the JSON reader already checked UTF-8).
std::expected<std::string, Error> get_name(const json& v, std::string_view path, std::size_t max_bytes,
                                           std::string_view what) {
  if (!v.is_string()) return wrong_type(path, what, v);
  const auto& s = v.get_ref<const std::string&>();
  if (s.empty() || s.size() > max_bytes) {
    return field_error(path, "expected " + std::string(what) + " of 1 to " + std::to_string(max_bytes) +
                                 " bytes, found " + std::to_string(s.size()) + " bytes");
  }
  for (unsigned char c : s) {
    if (c < 0x20 || c == 0x7f) {
      return field_error(path, "expected " + std::string(what) + " without control characters, found byte " +
                                   std::to_string(c));
    }
  }
  return s;
}

std::expected<Location, Error> get_location(const json& v, std::string_view path) {
  Location loc;
  if (v.is_string()) {
    auto name = get_name(v, path, kMaxLocationNameBytes, "a locus name");
    if (!name) return std::unexpected(name.error());
    loc.name = std::move(*name);
    return loc;
  }
  if (v.is_array() && v.size() == 3) {
    std::array<double, 3> p{};
    for (std::size_t i = 0; i < 3; ++i) {
      auto d = get_number(v[i], std::string(path) + "[" + std::to_string(i) + "]", -10.0, 10.0);
      if (!d) return std::unexpected(d.error());
      p[i] = *d;
    }
    loc.position = p;
    return loc;
  }
  return wrong_type(path, "a locus name or an array [x, y, z] of metres", v);
}

std::expected<SayItem, Error> get_item(const json& v, const std::string& path, const ParseLimits& limits) {
  SayItem item;
  if (v.is_string()) {
    auto g = get_name(v, path, limits.max_gloss_bytes, "a gloss");
    if (!g) return std::unexpected(g.error());
    item.gloss = std::move(*g);
    return item;
  }
  if (!v.is_object()) return wrong_type(path, "a gloss string or an object with \"gloss\"", v);
  if (auto s = only_fields(v, path, {"gloss", "reverse", "speed", "repeat", "location"}); !s) {
    return std::unexpected(s.error());
  }
  auto g = v.find("gloss");
  if (g == v.end()) return field_error(path + ".gloss", "missing; expected a gloss string");
  auto name = get_name(*g, path + ".gloss", limits.max_gloss_bytes, "a gloss");
  if (!name) return std::unexpected(name.error());
  item.gloss = std::move(*name);
  if (auto r = v.find("reverse"); r != v.end()) {
    auto b = get_bool(*r, path + ".reverse");
    if (!b) return std::unexpected(b.error());
    item.reverse = *b;
  }
  if (auto s = v.find("speed"); s != v.end()) {
    auto d = get_number(*s, path + ".speed", kMinSpeed, kMaxSpeed);
    if (!d) return std::unexpected(d.error());
    item.speed = *d;
  }
  if (auto r = v.find("repeat"); r != v.end()) {
    auto n = get_uint(*r, path + ".repeat", 1, kMaxRepeat);
    if (!n) return std::unexpected(n.error());
    item.repeat = static_cast<std::uint32_t>(*n);
  }
  if (auto l = v.find("location"); l != v.end()) {
    auto loc = get_location(*l, path + ".location");
    if (!loc) return std::unexpected(loc.error());
    item.location = std::move(*loc);
  }
  return item;
}

// Fields shared by say and replace: glosses, priority, fingerspell.
Step get_say(const json& root, const ParseLimits& limits, SayRequest& say) {
  auto g = root.find("glosses");
  if (g == root.end()) return field_error("glosses", "missing; expected an array of glosses");
  if (!g->is_array()) return wrong_type("glosses", "an array of glosses", *g);
  if (g->empty() || g->size() > limits.max_glosses) {
    return field_error("glosses", "expected 1 to " + std::to_string(limits.max_glosses) + " items, found " +
                                      std::to_string(g->size()));
  }
  say.glosses.reserve(g->size());
  for (std::size_t i = 0; i < g->size(); ++i) {
    auto item = get_item((*g)[i], "glosses[" + std::to_string(i) + "]", limits);
    if (!item) return std::unexpected(item.error());
    say.glosses.push_back(std::move(*item));
  }
  if (auto p = root.find("priority"); p != root.end()) {
    if (p->is_string() && *p == "queue") {
      say.priority = Priority::queue;
    } else if (p->is_string() && *p == "interrupt") {
      say.priority = Priority::interrupt;
    } else {
      return wrong_type("priority", "\"queue\" or \"interrupt\"", *p);
    }
  }
  if (auto f = root.find("fingerspell"); f != root.end()) {
    auto b = get_bool(*f, "fingerspell");
    if (!b) return std::unexpected(b.error());
    say.fingerspell = *b;
  }
  return {};
}

std::expected<EventMask, Error> get_events(const json& root) {
  auto e = root.find("events");
  if (e == root.end()) return kAllEvents;
  if (!e->is_array() || e->empty() || e->size() > 64) {
    return wrong_type("events", "a non-empty array of event names", *e);
  }
  EventMask mask = 0;
  for (std::size_t i = 0; i < e->size(); ++i) {
    const json& v = (*e)[i];
    const std::string path = "events[" + std::to_string(i) + "]";
    std::optional<EventKind> kind;
    if (v.is_string()) kind = event_kind_from_string(v.get_ref<const std::string&>());
    if (!kind) {
      std::string list;
      for (auto n : kEventNames) list += (list.empty() ? "" : ", ") + std::string(n);
      return wrong_type(path, "an event name (" + list + ")", v);
    }
    mask |= event_bit(*kind);
  }
  return mask;
}

std::expected<Property, Error> get_property_name(const json& root) {
  auto p = root.find("property");
  if (p == root.end()) return field_error("property", "missing; expected speed, camera, idle or gaze");
  std::optional<Property> prop;
  if (p->is_string()) prop = property_from_string(p->get_ref<const std::string&>());
  if (!prop) return wrong_type("property", "one of speed, camera, idle, gaze", *p);
  return *prop;
}

std::expected<PropertyValue, Error> get_property_value(const json& root, Property property) {
  auto v = root.find("value");
  if (v == root.end()) return field_error("value", "missing; expected the property's new value");
  switch (property) {
    case Property::speed: {
      auto d = get_number(*v, "value", kMinSpeed, kMaxSpeed);
      if (!d) return std::unexpected(d.error());
      return PropertyValue(*d);
    }
    case Property::camera: {
      auto s = get_name(*v, "value", kMaxCameraBytes, "a camera preset name");
      if (!s) return std::unexpected(s.error());
      return PropertyValue(std::move(*s));
    }
    case Property::idle: {
      auto b = get_bool(*v, "value");
      if (!b) return std::unexpected(b.error());
      return PropertyValue(*b);
    }
    case Property::gaze: {
      // true or "generated", "viewer", false or "off"; kept as true, "viewer" or false.
      if (v->is_boolean()) return PropertyValue(v->get<bool>());
      if (v->is_string()) {
        const auto& name = v->get_ref<const std::string&>();
        if (name == "generated") return PropertyValue(true);
        if (name == "off") return PropertyValue(false);
        if (name == "viewer") return PropertyValue(std::string(kGazeViewer));
      }
      return wrong_type("value", "true, false, \"generated\", \"viewer\" or \"off\"", *v);
    }
  }
  return field_error("property", "unknown property");
}

std::expected<UtteranceId, Error> get_utterance(const json& v) {
  auto u = get_uint(v, "utterance", 1, std::numeric_limits<std::int64_t>::max());
  if (!u) return std::unexpected(u.error());
  return UtteranceId{*u};
}

std::expected<Command, Error> parse_command(const json& root, std::string_view name,
                                            const ParseLimits& limits, std::int64_t received_ns,
                                            std::optional<std::int64_t> request_id) {
  auto fields = [&](std::initializer_list<std::string_view> allowed) {
    return only_fields(root, "", allowed);
  };
  auto make_say = [&](SayRequest& say) -> Step {
    say.received_ns = received_ns;
    say.request_id = request_id;
    return get_say(root, limits, say);
  };
  if (name == "say") {
    if (auto s = fields({"command", "request_id", "glosses", "priority", "fingerspell"}); !s) {
      return std::unexpected(s.error());
    }
    SayCommand c;
    if (auto s = make_say(c.say); !s) return std::unexpected(s.error());
    return c;
  }
  if (name == "replace") {
    if (auto s = fields({"command", "request_id", "utterance", "glosses", "priority", "fingerspell"}); !s) {
      return std::unexpected(s.error());
    }
    ReplaceCommand c;
    auto u = root.find("utterance");
    if (u == root.end())
      return field_error("utterance", "missing; expected the id of the utterance to replace");
    auto id = get_utterance(*u);
    if (!id) return std::unexpected(id.error());
    c.utterance = *id;
    if (auto s = make_say(c.say); !s) return std::unexpected(s.error());
    return c;
  }
  if (name == "cancel") {
    if (auto s = fields({"command", "request_id", "utterance"}); !s) return std::unexpected(s.error());
    CancelCommand c;
    if (auto u = root.find("utterance"); u != root.end()) {
      auto id = get_utterance(*u);
      if (!id) return std::unexpected(id.error());
      c.utterance = *id;
    }
    return c;
  }
  if (name == "list-glosses") {
    if (auto s = fields({"command", "request_id"}); !s) return std::unexpected(s.error());
    return ListGlossesCommand{};
  }
  if (name == "get") {
    if (auto s = fields({"command", "request_id", "property"}); !s) return std::unexpected(s.error());
    auto p = get_property_name(root);
    if (!p) return std::unexpected(p.error());
    return GetCommand{*p};
  }
  if (name == "set") {
    if (auto s = fields({"command", "request_id", "property", "value"}); !s)
      return std::unexpected(s.error());
    auto p = get_property_name(root);
    if (!p) return std::unexpected(p.error());
    auto v = get_property_value(root, *p);
    if (!v) return std::unexpected(v.error());
    return SetCommand{*p, std::move(*v)};
  }
  if (name == "subscribe" || name == "unsubscribe") {
    if (auto s = fields({"command", "request_id", "events"}); !s) return std::unexpected(s.error());
    auto m = get_events(root);
    if (!m) return std::unexpected(m.error());
    if (name == "subscribe") return SubscribeCommand{*m};
    return UnsubscribeCommand{*m};
  }
  if (name == "ping") {
    if (auto s = fields({"command", "request_id"}); !s) return std::unexpected(s.error());
    return PingCommand{};
  }
  if (name == "stats") {
    if (auto s = fields({"command", "request_id", "reset"}); !s) return std::unexpected(s.error());
    StatsCommand c;
    if (auto r = root.find("reset"); r != root.end()) {
      auto b = get_bool(*r, "reset");
      if (!b) return std::unexpected(b.error());
      c.reset = *b;
    }
    return c;
  }
  return field_error(
      "command",
      "unknown command \"" + std::string(name) +
          "\"; expected say, cancel, replace, list-glosses, get, set, subscribe, unsubscribe, ping or stats",
      ErrorCode::unsupported);
}

}  // namespace

std::string_view to_string(Property property) {
  return kPropertyNames[static_cast<std::size_t>(property)];
}

std::optional<Property> property_from_string(std::string_view name) {
  for (std::size_t i = 0; i < kPropertyNames.size(); ++i) {
    if (kPropertyNames[i] == name) return static_cast<Property>(i);
  }
  return std::nullopt;
}

std::string_view to_string(EventKind kind) {
  return kEventNames[static_cast<std::size_t>(kind)];
}

std::optional<EventKind> event_kind_from_string(std::string_view name) {
  for (std::size_t i = 0; i < kEventNames.size(); ++i) {
    if (kEventNames[i] == name) return static_cast<EventKind>(i);
  }
  return std::nullopt;
}

std::string_view to_string(DoneReason reason) {
  switch (reason) {
    case DoneReason::finished:
      return "finished";
    case DoneReason::cancelled:
      return "cancelled";
    case DoneReason::replaced:
      return "replaced";
  }
  return "finished";
}

std::expected<Request, ParseFailure> parse_request(std::string_view line, const ParseLimits& limits,
                                                   std::int64_t received_ns) {
  auto failure = [](Error e, std::optional<std::int64_t> id = std::nullopt) {
    return std::unexpected(ParseFailure{std::move(e), id});
  };
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  if (line.size() > limits.max_line_bytes) {
    return failure(Error{ErrorCode::out_of_bounds, "line",
                         "line of " + std::to_string(line.size()) + " bytes; expected at most " +
                             std::to_string(limits.max_line_bytes)});
  }
  // nlohmann's lexer ends its input at a NUL byte: refuse NULs here, or "{...}\0garbage" would pass.
  if (const auto nul = line.find('\0'); nul != std::string_view::npos) {
    return failure(Error{ErrorCode::syntax, "line@byte " + std::to_string(nul),
                         "invalid JSON: NUL byte; expected UTF-8 text"});
  }
  json root;
  detail::JsonReadError read_error;
  if (!detail::read_json(line, limits.max_depth, root, read_error)) {
    return failure(Error{ErrorCode::syntax, "line@byte " + std::to_string(read_error.byte),
                         "invalid JSON: " + read_error.message});
  }
  if (!root.is_object()) {
    return failure(Error{ErrorCode::bad_value, "request", "expected a JSON object, found " + describe(root)});
  }
  Request request;
  if (auto id = root.find("request_id"); id != root.end()) {
    if (id->is_number_integer() &&
        !(id->is_number_unsigned() &&
          id->get<std::uint64_t>() > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()))) {
      request.request_id = id->get<std::int64_t>();
    } else {
      auto e = wrong_type("request_id", "an integer", *id);
      return failure(e.error());
    }
  }
  auto c = root.find("command");
  if (c == root.end()) {
    return failure(Error{ErrorCode::bad_value, "command", "missing; expected a command name"},
                   request.request_id);
  }
  if (!c->is_string())
    return failure(wrong_type("command", "a command name", *c).error(), request.request_id);
  try {
    auto command =
        parse_command(root, c->get_ref<const std::string&>(), limits, received_ns, request.request_id);
    if (!command) return failure(command.error(), request.request_id);
    request.command = std::move(*command);
  } catch (const std::exception& e) {
    // Not reached with the checks above; kept so that no exception can escape the library.
    return failure(Error{ErrorCode::bad_value, "request", e.what()}, request.request_id);
  }
  return request;
}

}  // namespace signcom::ipc
