#pragma once
// Private to the C3D reader: the parameter section (groups and parameters) and typed access to the
// few parameters the reader uses.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "c3d_bytes.h"
#include "signcom/core/error.h"
#include "signcom/core/strfmt.h"

namespace signcom::import::c3d_detail {

// One parameter record. `data_offset` is the absolute file offset of its first data byte and
// `element_count` the product of its dimensions (1 for a scalar); the data fits in the file.
struct C3dParameter {
  std::string group;  // name of the owning group, upper case ("" when no group record has its id)
  std::string name;   // upper case
  std::int8_t group_id = 0;
  std::int8_t type = 0;  // -1 char, 1 byte, 2 int16, 4 float
  bool locked = false;
  std::vector<std::uint8_t> dimensions;
  std::size_t element_count = 1;
  std::size_t data_offset = 0;
  std::size_t record_offset = 0;  // offset of the record's name-length byte

  std::size_t element_size() const { return type < 0 ? 1u : static_cast<std::size_t>(type); }
};

struct C3dParameters {
  std::vector<C3dParameter> parameters;
  // Returns the parameter `group:name` (names compared case-insensitively), or nullptr.
  const C3dParameter* find(std::string_view group, std::string_view name) const;
};

// Parses the records that start at `offset` (4 bytes after the parameter header) and before
// `section_end` (the end of the blocks that the parameter header's byte 2 counts, at most the file
// size). The section ends at that offset, at a name length or id of 0, or after a record whose offset
// to the next does not step forward inside the section: 0 (the last record by the format), a value
// below 2, or one that points at or past `section_end`. The last two are writer bugs that the Python
// reader `c3d` also reads past: sample02/sgi_*.c3d of the c3d.org sample set stores its last
// record's offset in Intel byte order, c3d.org sample18 ends with an offset of -1. A record's
// data must lie inside the file. `source` names the input in errors ("<source>@byte N").
Result<C3dParameters> parse_c3d_parameters(const C3dBytes& bytes, std::size_t offset, std::size_t section_end,
                                           std::string_view source);

// Typed reads of the first element. Errors name the parameter's data offset.
// As an unsigned count: int16 read as unsigned 16-bit (writers store counts above 32767 that way),
// byte as unsigned, float rounded when finite, non-negative and within 32 bits.
Result<std::uint32_t> c3d_parameter_count(const C3dBytes& bytes, const C3dParameter& p,
                                          std::string_view source);
// As a float: float as stored (finite), int16 and byte converted.
Result<float> c3d_parameter_float(const C3dBytes& bytes, const C3dParameter& p, std::string_view source);
// A char parameter as strings: dimensions [length, count...] give count strings of `length` chars
// each (one string for zero or one dimension), trailing blanks and NULs trimmed. Other types give
// an error.
Result<std::vector<std::string>> c3d_parameter_strings(const C3dBytes& bytes, const C3dParameter& p,
                                                       std::string_view source);

// "<source>@byte N".
std::string c3d_where(std::string_view source, std::size_t offset);

// File bytes fit to quote in a message: printable ASCII stays as it is except that a backslash and a
// single quote get a backslash before them; every other byte becomes \xNN (two lower-case hex
// digits). An error message so never holds raw bytes of the file.
std::string c3d_escaped(std::string_view bytes);

}  // namespace signcom::import::c3d_detail
