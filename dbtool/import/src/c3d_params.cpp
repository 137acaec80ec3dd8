// C3D parameter section: a list of records, each a group (negative id) or a parameter (positive id
// naming its group). Record layout: int8 name length (negative when locked), int8 id, name, int16
// offset from this field to the next record (0 on the last), then for a group a description
// (uint8 length + chars) and for a parameter int8 type, uint8 dimension count, the dimensions, the
// data (|type| bytes per element) and a description. The section spans the number of 512-byte blocks
// that byte 2 of its 4-byte header gives; records are read inside it only.

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>

#include "c3d_params.h"

namespace signcom::import::c3d_detail {
namespace {

std::string upper(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return out;
}

std::string read_chars(const C3dBytes& bytes, std::size_t offset, std::size_t count) {
  std::string out(count, '\0');
  for (std::size_t i = 0; i < count; ++i) out[i] = static_cast<char>(bytes.u8(offset + i));
  return out;
}

std::string_view trim_right(std::string_view s) {
  while (!s.empty() && (s.back() == ' ' || s.back() == '\0')) s.remove_suffix(1);
  return s;
}

std::unexpected<Error> truncated_at(std::string_view source, std::size_t offset, std::string_view what,
                                    std::size_t need, std::size_t size) {
  return fail(
      ErrorCode::truncated, c3d_where(source, offset),
      strfmt("found the end of the file (size {}) inside {}, expected {} more bytes", size, what, need));
}

// "GROUP:NAME" of a parameter, escaped for a message.
std::string full_name(const C3dParameter& p) {
  return c3d_escaped(p.group) + ":" + c3d_escaped(p.name);
}

std::string type_name(std::int8_t type) {
  switch (type) {
    case -1:
      return "char";
    case 1:
      return "byte";
    case 2:
      return "int16";
    case 4:
      return "float";
    default:
      return strfmt("type {}", type);
  }
}

}  // namespace

std::string c3d_where(std::string_view source, std::size_t offset) {
  return strfmt("{}@byte {}", source, offset);
}

std::string c3d_escaped(std::string_view bytes) {
  std::string out;
  out.reserve(bytes.size());
  for (const char c : bytes) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '\\' || c == '\'') {
      out += '\\';
      out += c;
    } else if (u >= 0x20 && u < 0x7f) {
      out += c;
    } else {
      out += strfmt("\\x{:02x}", u);
    }
  }
  return out;
}

const C3dParameter* C3dParameters::find(std::string_view group, std::string_view name) const {
  const std::string g = upper(group), n = upper(name);
  for (const C3dParameter& p : parameters) {
    if (p.group == g && p.name == n) return &p;
  }
  return nullptr;
}

Result<C3dParameters> parse_c3d_parameters(const C3dBytes& bytes, std::size_t offset, std::size_t section_end,
                                           std::string_view source) {
  C3dParameters out;
  std::map<std::int8_t, std::string> groups;
  const std::size_t end = std::min(section_end, bytes.size());
  std::size_t pos = offset;
  while (pos < end && bytes.has(pos, 2)) {
    const std::int8_t name_length = bytes.i8(pos);
    const std::int8_t id = bytes.i8(pos + 1);
    if (name_length == 0 || id == 0) break;  // End of the section.
    const std::size_t length = static_cast<std::size_t>(name_length < 0 ? -name_length : name_length);
    const std::size_t name_at = pos + 2;
    if (!bytes.has(name_at, length + 2)) {
      return truncated_at(source, name_at, "a parameter record's name", length + 2, bytes.size());
    }
    const std::string name = upper(read_chars(bytes, name_at, length));
    const std::string shown = c3d_escaped(name);
    const std::size_t link_at = name_at + length;
    const std::int16_t link = bytes.i16(link_at);
    const std::size_t body = link_at + 2;
    // The offset counts from the link field; anything but a step forward inside the section makes
    // this record the last (see the header).
    const bool last = link < 2 || link_at + static_cast<std::size_t>(link) >= end;
    if (id < 0) {
      groups[static_cast<std::int8_t>(-id)] = name;
    } else {
      if (!bytes.has(body, 2)) {
        return truncated_at(source, body, strfmt("parameter '{}'", shown), 2, bytes.size());
      }
      C3dParameter p;
      p.name = name;
      p.group_id = id;
      p.locked = name_length < 0;
      p.record_offset = pos;
      p.type = bytes.i8(body);
      if (p.type != -1 && p.type != 1 && p.type != 2 && p.type != 4) {
        return fail(ErrorCode::bad_value, c3d_where(source, body),
                    strfmt("parameter '{}' has type {}, expected -1 (char), 1 (byte), 2 (int16) or 4 (float)",
                           shown, p.type));
      }
      const std::size_t dim_count = bytes.u8(body + 1);
      if (!bytes.has(body + 2, dim_count)) {
        return truncated_at(source, body + 2, strfmt("the dimensions of parameter '{}'", shown), dim_count,
                            bytes.size());
      }
      p.data_offset = body + 2 + dim_count;
      const std::size_t available = bytes.size() - p.data_offset;
      std::size_t data_size = p.element_size();
      for (std::size_t d = 0; d < dim_count; ++d) {
        const std::uint8_t dim = bytes.u8(body + 2 + d);
        p.dimensions.push_back(dim);
        p.element_count *= dim;
        data_size *= dim;
        // Products stay small: each step is checked against the bytes left before the next multiply.
        if (data_size > available) {
          return truncated_at(source, p.data_offset,
                              strfmt("the data of parameter '{}' ({} dimensions)", shown, dim_count),
                              data_size, bytes.size());
        }
      }
      if (data_size > available) {
        return truncated_at(source, p.data_offset, strfmt("the data of parameter '{}'", shown), data_size,
                            bytes.size());
      }
      out.parameters.push_back(std::move(p));
    }
    if (last) break;
    pos = link_at + static_cast<std::size_t>(link);
  }
  for (C3dParameter& p : out.parameters) {
    if (auto it = groups.find(p.group_id); it != groups.end()) p.group = it->second;
  }
  return out;
}

Result<std::uint32_t> c3d_parameter_count(const C3dBytes& bytes, const C3dParameter& p,
                                          std::string_view source) {
  if (p.element_count == 0) {
    return fail(ErrorCode::bad_value, c3d_where(source, p.data_offset),
                strfmt("parameter {} has no elements, expected a number", full_name(p)));
  }
  switch (p.type) {
    case 1:
      return bytes.u8(p.data_offset);
    case 2:
      return bytes.u16(p.data_offset);
    case 4: {
      const float v = bytes.f32(p.data_offset);
      if (!(v >= 0.0f) || !(v <= 4294967295.0f)) {
        return fail(ErrorCode::bad_value, c3d_where(source, p.data_offset),
                    strfmt("parameter {} is {}, expected a count from 0 to 2^32-1", full_name(p), v));
      }
      return static_cast<std::uint32_t>(std::lround(static_cast<double>(v)));
    }
    default:
      return fail(ErrorCode::bad_value, c3d_where(source, p.record_offset),
                  strfmt("parameter {} is {}, expected a number", full_name(p), type_name(p.type)));
  }
}

Result<float> c3d_parameter_float(const C3dBytes& bytes, const C3dParameter& p, std::string_view source) {
  if (p.element_count == 0) {
    return fail(ErrorCode::bad_value, c3d_where(source, p.data_offset),
                strfmt("parameter {} has no elements, expected a number", full_name(p)));
  }
  switch (p.type) {
    case 1:
      return static_cast<float>(bytes.u8(p.data_offset));
    case 2:
      return static_cast<float>(bytes.i16(p.data_offset));
    case 4: {
      const float v = bytes.f32(p.data_offset);
      if (!std::isfinite(v)) {
        return fail(ErrorCode::bad_value, c3d_where(source, p.data_offset),
                    strfmt("parameter {} is {}, expected a finite number", full_name(p), v));
      }
      return v;
    }
    default:
      return fail(ErrorCode::bad_value, c3d_where(source, p.record_offset),
                  strfmt("parameter {} is {}, expected a number", full_name(p), type_name(p.type)));
  }
}

Result<std::vector<std::string>> c3d_parameter_strings(const C3dBytes& bytes, const C3dParameter& p,
                                                       std::string_view source) {
  if (p.type != -1) {
    return fail(ErrorCode::bad_value, c3d_where(source, p.record_offset),
                strfmt("parameter {} is {}, expected char", full_name(p), type_name(p.type)));
  }
  std::vector<std::string> out;
  const std::size_t length = p.dimensions.empty() ? 1 : p.dimensions[0];
  const std::size_t count = length == 0 ? 0 : p.element_count / length;
  out.reserve(count);
  for (std::size_t i = 0; i < count; ++i) {
    const std::string s = read_chars(bytes, p.data_offset + i * length, length);
    out.emplace_back(trim_right(s));
  }
  return out;
}

}  // namespace signcom::import::c3d_detail
