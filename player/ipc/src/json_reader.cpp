#include "json_reader.h"

#include <exception>
#include <new>
#include <vector>

namespace signcom::ipc::detail {
namespace {

using json = nlohmann::json;

// Builds the DOM on an explicit stack of containers (no recursion). Its methods return false to stop
// the parser; the reason is kept in `failure`.
class Builder {
 public:
  Builder(json& root, std::size_t max_depth) : root_(root), max_depth_(max_depth) {
    stack_.reserve(max_depth);
  }

  bool null() { return add(json(nullptr)); }
  bool boolean(bool v) { return add(json(v)); }
  bool number_integer(json::number_integer_t v) { return add(json(v)); }
  bool number_unsigned(json::number_unsigned_t v) { return add(json(v)); }
  bool number_float(json::number_float_t v, const json::string_t&) { return add(json(v)); }
  bool string(json::string_t& v) { return add(json(std::move(v))); }
  bool binary(json::binary_t&) {
    failure = "binary values are not JSON";
    return false;
  }
  bool start_object(std::size_t) { return open(json::value_t::object); }
  bool start_array(std::size_t) { return open(json::value_t::array); }
  bool end_object() { return close(); }
  bool end_array() { return close(); }
  bool key(json::string_t& k) {
    json& object = *stack_.back();
    if (object.contains(k)) {
      failure = "duplicate key \"" + k + "\"";
      return false;
    }
    pending_key_ = &object[k];
    return true;
  }
  bool parse_error(std::size_t position, const std::string&, const nlohmann::detail::exception& ex) {
    failure = ex.what();
    position_ = position;
    return false;
  }

  std::string failure;
  std::size_t position_ = 0;

 private:
  bool add(json value) {
    if (stack_.empty()) {
      root_ = std::move(value);
      last_ = &root_;
    } else if (stack_.back()->is_array()) {
      stack_.back()->push_back(std::move(value));
      last_ = &stack_.back()->back();
    } else {
      *pending_key_ = std::move(value);
      last_ = pending_key_;
    }
    return true;
  }
  bool open(json::value_t type) {
    if (stack_.size() + 1 > max_depth_) {
      failure = "nesting deeper than " + std::to_string(max_depth_) + " levels";
      return false;
    }
    add(json(type));
    stack_.push_back(last_);
    return true;
  }
  bool close() {
    stack_.pop_back();
    return true;
  }

  json& root_;
  std::size_t max_depth_;
  std::vector<json*> stack_;
  json* pending_key_ = nullptr;
  json* last_ = nullptr;
};

// Strips nlohmann's "[json.exception.parse_error.101] parse error at line 1, column 4: " prefix.
std::string tidy(std::string message) {
  if (auto p = message.find("] "); p != std::string::npos && message.starts_with("[json.exception")) {
    message.erase(0, p + 2);
  }
  if (message.starts_with("parse error at line 1, ")) message.erase(0, 23);
  return message;
}

}  // namespace

bool read_json(std::string_view text, std::size_t max_depth, json& out, JsonReadError& error) {
  try {
    Builder builder(out, max_depth);
    const bool ok = json::sax_parse(text.begin(), text.end(), &builder, json::input_format_t::json, true);
    if (ok) return true;
    error.message = builder.failure.empty() ? std::string("invalid JSON") : tidy(builder.failure);
    error.byte = builder.position_;
    out = nullptr;
    return false;
  } catch (const std::bad_alloc&) {
    error.message = "out of memory while parsing";
  } catch (const std::exception& e) {
    error.message = tidy(e.what());
  }
  out = nullptr;
  return false;
}

}  // namespace signcom::ipc::detail
