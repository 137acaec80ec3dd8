// Reply and event lines. Events are written by hand into the caller's buffer so that publishing from
// the frame loop allocates nothing once the buffers have grown; reply data goes through nlohmann.

#include <charconv>
#include <cmath>
#include <cstdio>

#include <nlohmann/json.hpp>

#include "signcom/ipc/protocol.h"

namespace signcom::ipc {
namespace {

using json = nlohmann::ordered_json;  // members in the order written

void append_int(std::string& out, std::int64_t v) {
  char buf[24];
  auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, static_cast<std::size_t>(end - buf));
}

void append_uint(std::string& out, std::uint64_t v) {
  char buf[24];
  auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, static_cast<std::size_t>(end - buf));
}

void append_request_id(std::string& out, std::optional<std::int64_t> id) {
  out += "{\"request_id\":";
  if (id) {
    append_int(out, *id);
  } else {
    out += "null";
  }
}

// Length of the valid UTF-8 sequence at s[i], or 0 when the byte there does not start one.
std::size_t utf8_length(std::string_view s, std::size_t i) {
  const auto b0 = static_cast<unsigned char>(s[i]);
  std::size_t n = 0;
  std::uint32_t min = 0;
  std::uint32_t cp = 0;
  if (b0 < 0x80) return 1;
  if ((b0 & 0xE0) == 0xC0) {
    n = 2, min = 0x80, cp = b0 & 0x1Fu;
  } else if ((b0 & 0xF0) == 0xE0) {
    n = 3, min = 0x800, cp = b0 & 0x0Fu;
  } else if ((b0 & 0xF8) == 0xF0) {
    n = 4, min = 0x10000, cp = b0 & 0x07u;
  } else {
    return 0;
  }
  if (i + n > s.size()) return 0;
  for (std::size_t k = 1; k < n; ++k) {
    const auto b = static_cast<unsigned char>(s[i + k]);
    if ((b & 0xC0) != 0x80) return 0;
    cp = (cp << 6) | (b & 0x3Fu);
  }
  if (cp < min || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return 0;
  return n;
}

void field_name(std::string& out, std::string_view name) {
  out += ",\"";
  out += name;
  out += "\":";
}

json plan_object(const PlanSummary& plan) {
  json signs = json::array();
  for (const auto& s : plan.signs) {
    signs.push_back(
        {{"gloss", s.gloss},
         {"fingerspelled", s.fingerspelled},
         {"motion", {{"sequence", s.sequence}, {"frame_in", s.frame_in}, {"frame_out", s.frame_out}}},
         {"start_offset_ns", s.start_offset_ns},
         {"duration_ns", s.duration_ns}});
  }
  return {{"utterance", plan.utterance},
          {"signs", std::move(signs)},
          {"fingerspelled", plan.fingerspelled_words},
          {"expected_duration_ns", plan.expected_duration_ns},
          {"expected_start_ns", plan.expected_start_ns},
          {"planned_ns", plan.planned_ns}};
}

std::string dump(const json& j) {
  return j.dump(-1, ' ', false, json::error_handler_t::replace);
}

}  // namespace

void append_json_string(std::string& out, std::string_view s) {
  out += '"';
  for (std::size_t i = 0; i < s.size();) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += static_cast<char>(c);
      ++i;
    } else if (c < 0x20 || c == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(c));
      out += buf;
      ++i;
    } else if (c < 0x80) {
      out += static_cast<char>(c);
      ++i;
    } else if (const std::size_t n = utf8_length(s, i); n > 0) {
      out.append(s.substr(i, n));
      i += n;
    } else {
      out += "\xEF\xBF\xBD";  // U+FFFD for each byte that does not start a valid sequence
      ++i;
    }
  }
  out += '"';
}

void append_success_reply(std::string& out, std::optional<std::int64_t> request_id,
                          std::string_view data_json) {
  append_request_id(out, request_id);
  out += ",\"error\":\"success\",\"data\":";
  out += data_json.empty() ? std::string_view("null") : data_json;
  out += "}\n";
}

void append_error_reply(std::string& out, std::optional<std::int64_t> request_id, const Error& error) {
  append_request_id(out, request_id);
  out += ",\"error\":";
  append_json_string(out, error.to_string());
  out += ",\"code\":";
  append_json_string(out, to_string(error.code));
  out += ",\"where\":";
  append_json_string(out, error.where);
  out += ",\"data\":null}\n";
}

void append_event(std::string& out, const Event& e) {
  out += "{\"event\":\"";
  out += to_string(e.kind);
  out += '"';
  if (e.utterance != 0) {
    field_name(out, "utterance");
    append_uint(out, e.utterance);
  }
  if (e.sign_index >= 0) {
    field_name(out, "index");
    append_int(out, e.sign_index);
  }
  if (!e.gloss.empty()) {
    field_name(out, "gloss");
    append_json_string(out, e.gloss);
  }
  if (e.kind == EventKind::utterance_done) {
    field_name(out, "reason");
    append_json_string(out, to_string(e.reason));
  }
  if (e.kind == EventKind::underrun) {
    field_name(out, "frames");
    append_uint(out, e.count);
  }
  if (e.received_ns != 0) {
    field_name(out, "received_ns");
    append_int(out, e.received_ns);
  }
  if (e.planned_ns != 0) {
    field_name(out, "planned_ns");
    append_int(out, e.planned_ns);
  }
  if (e.shown_ns != 0) {
    field_name(out, "shown_ns");
    append_int(out, e.shown_ns);
  }
  if (!e.message.empty()) {
    field_name(out, "message");
    append_json_string(out, e.message);
  }
  out += "}\n";
}

void append_accepted_event(std::string& out, const PlanSummary& plan, std::int64_t received_ns,
                           std::optional<std::int64_t> request_id) {
  json j = {{"event", "accepted"},
            {"utterance", plan.utterance},
            {"received_ns", received_ns},
            {"planned_ns", plan.planned_ns},
            {"plan", plan_object(plan)}};
  j["request_id"] = request_id ? json(*request_id) : json(nullptr);
  out += dump(j);
  out += '\n';
}

std::string plan_json(const PlanSummary& plan) {
  return dump(plan_object(plan));
}

std::string gloss_counts_json(const std::vector<GlossCount>& glosses) {
  json list = json::array();
  for (const auto& g : glosses) list.push_back({{"gloss", g.gloss}, {"count", g.count}});
  return dump(json{{"glosses", std::move(list)}});
}

std::string property_json(Property property, const PropertyValue& value) {
  json v;
  if (const bool* b = std::get_if<bool>(&value)) {
    v = *b;
  } else if (const double* d = std::get_if<double>(&value)) {
    v = std::isfinite(*d) ? json(*d) : json(nullptr);
  } else {
    v = std::get<std::string>(value);
  }
  return dump(json{{"property", to_string(property)}, {"value", std::move(v)}});
}

}  // namespace signcom::ipc
