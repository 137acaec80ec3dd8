#include "meshopt_views.h"

#include <meshoptimizer.h>

#include <algorithm>
#include <map>
#include <nlohmann/json.hpp>

#include "glb_container.h"
#include "signcom/core/strfmt.h"

namespace signcom::render::detail {
namespace {

using nlohmann::json;
using Mode = CompressedView::Mode;
using Filter = CompressedView::Filter;

const std::string kExt = "EXT_meshopt_compression";
// What a fallback buffer becomes for tinygltf: one byte, replaced by the decoded views later.
const std::string kPlaceholderUri = "data:application/octet-stream;base64,AA==";

// Each 16 decoded bytes of an attribute stream cost at least 2 header bits, each triangle one code
// byte, each index of a sequence one byte: no valid stream decodes to more than 64 times its size.
constexpr std::uint64_t kMaxRatio = 64;
// Slack per view between views of a fallback buffer (alignment padding) before its size is refused.
constexpr std::uint64_t kPaddingPerView = 4096;

const char* mode_name(Mode m) {
  switch (m) {
    case Mode::attributes:
      return "ATTRIBUTES";
    case Mode::triangles:
      return "TRIANGLES";
    case Mode::indices:
      return "INDICES";
  }
  return "?";
}

std::string view_where(const std::string& source, std::size_t view) {
  return strfmt("{} bufferView {} {}", source, view, kExt);
}

// `obj[key]` as a non-negative integer; `fallback` when absent (an error when there is none).
Result<std::uint64_t> uint_field(const json& obj, const char* key, std::optional<std::uint64_t> fallback,
                                 const std::string& where) {
  const auto it = obj.find(key);
  if (it == obj.end()) {
    if (fallback) return *fallback;
    return fail(ErrorCode::bad_value, where, strfmt("'{}' is missing", key));
  }
  if (!it->is_number_unsigned()) {
    return fail(ErrorCode::bad_value, where,
                strfmt("'{}' is {}, not a non-negative integer", key, it->dump()));
  }
  return it->get<std::uint64_t>();
}

// `obj[key]` as a string; `fallback` when absent (an error when there is none).
Result<std::string> string_field(const json& obj, const char* key, std::optional<std::string> fallback,
                                 const std::string& where) {
  const auto it = obj.find(key);
  if (it == obj.end()) {
    if (fallback) return *fallback;
    return fail(ErrorCode::bad_value, where, strfmt("'{}' is missing", key));
  }
  if (!it->is_string())
    return fail(ErrorCode::bad_value, where, strfmt("'{}' is {}, not a string", key, it->dump()));
  return it->get<std::string>();
}

// The extension's object in `object`.extensions, or nullptr.
const json* extension_of(const json& object) {
  if (!object.is_object()) return nullptr;
  const auto exts = object.find("extensions");
  if (exts == object.end() || !exts->is_object()) return nullptr;
  const auto ext = exts->find(kExt);
  return ext == exts->end() ? nullptr : &*ext;
}

void erase_extension(json& object) {
  if (!object.is_object() || !object.contains("extensions") || !object["extensions"].is_object()) return;
  object["extensions"].erase(kExt);
  if (object["extensions"].empty()) object.erase("extensions");
}

Result<std::pair<Mode, Filter>> parse_mode_filter(const json& ext, const std::string& where) {
  auto mode = string_field(ext, "mode", std::nullopt, where);
  if (!mode) return std::unexpected(mode.error());
  auto filter = string_field(ext, "filter", "NONE", where);
  if (!filter) return std::unexpected(filter.error());
  std::pair<Mode, Filter> out;
  if (*mode == "ATTRIBUTES") {
    out.first = Mode::attributes;
  } else if (*mode == "TRIANGLES") {
    out.first = Mode::triangles;
  } else if (*mode == "INDICES") {
    out.first = Mode::indices;
  } else {
    return fail(ErrorCode::bad_value, where,
                strfmt("mode '{}' (expected ATTRIBUTES, TRIANGLES or INDICES)", *mode));
  }
  if (*filter == "NONE") {
    out.second = Filter::none;
  } else if (*filter == "OCTAHEDRAL") {
    out.second = Filter::octahedral;
  } else if (*filter == "QUATERNION") {
    out.second = Filter::quaternion;
  } else if (*filter == "EXPONENTIAL") {
    out.second = Filter::exponential;
  } else {
    return fail(ErrorCode::bad_value, where,
                strfmt("filter '{}' (expected NONE, OCTAHEDRAL, QUATERNION or EXPONENTIAL)", *filter));
  }
  return out;
}

// The extension's rules on byteStride, count and filter for each mode (its "JSON schema updates").
Result<void> check_layout(const CompressedView& v, const std::string& where) {
  const std::size_t s = v.stride;
  if (v.mode == Mode::attributes && (s == 0 || s % 4 != 0 || s > 256)) {
    return fail(ErrorCode::bad_value, where,
                strfmt("ATTRIBUTES needs a byteStride of 4 to 256 in fours, not {}", s));
  }
  if (v.mode != Mode::attributes) {
    if (s != 2 && s != 4) {
      return fail(ErrorCode::bad_value, where,
                  strfmt("{} needs a byteStride of 2 or 4, not {}", mode_name(v.mode), s));
    }
    if (v.filter != Filter::none) {
      return fail(ErrorCode::bad_value, where, strfmt("{} takes no filter", mode_name(v.mode)));
    }
  }
  if (v.mode == Mode::triangles && v.count % 3 != 0) {
    return fail(ErrorCode::bad_value, where, strfmt("TRIANGLES count {} is not a multiple of 3", v.count));
  }
  if (v.filter == Filter::octahedral && s != 4 && s != 8) {
    return fail(ErrorCode::bad_value, where, strfmt("OCTAHEDRAL needs a byteStride of 4 or 8, not {}", s));
  }
  if (v.filter == Filter::quaternion && s != 8) {
    return fail(ErrorCode::bad_value, where, strfmt("QUATERNION needs a byteStride of 8, not {}", s));
  }
  return {};
}

// The compressed view `index` (`bv` its JSON, `ext` its extension object), `n_buffers` buffers.
Result<CompressedView> parse_view(const json& bv, const json& ext, std::size_t index, std::size_t n_buffers,
                                  const std::string& source) {
  const std::string where = view_where(source, index);
  if (!ext.is_object()) return fail(ErrorCode::bad_value, where, "the extension is not a JSON object");
  CompressedView v;
  v.view = index;
  auto buffer = uint_field(ext, "buffer", std::nullopt, where);
  if (!buffer) return std::unexpected(buffer.error());
  auto offset = uint_field(ext, "byteOffset", 0, where);
  if (!offset) return std::unexpected(offset.error());
  auto length = uint_field(ext, "byteLength", std::nullopt, where);
  if (!length) return std::unexpected(length.error());
  auto stride = uint_field(ext, "byteStride", std::nullopt, where);
  if (!stride) return std::unexpected(stride.error());
  auto count = uint_field(ext, "count", std::nullopt, where);
  if (!count) return std::unexpected(count.error());
  auto mf = parse_mode_filter(ext, where);
  if (!mf) return std::unexpected(mf.error());
  constexpr std::uint64_t kMaxCount = std::uint64_t{1} << 32;
  constexpr std::uint64_t kMaxBytes = std::uint64_t{1} << 40;
  if (*stride > 256 || *count > kMaxCount || *offset > kMaxBytes || *length > kMaxBytes) {
    return fail(ErrorCode::bad_value, where,
                strfmt("byteStride {}, count {}, byteOffset {} or byteLength {} out of range", *stride,
                       *count, *offset, *length));
  }
  if (*buffer >= n_buffers)
    return fail(ErrorCode::out_of_bounds, where, strfmt("buffer {} does not exist", *buffer));
  v.src_buffer = static_cast<std::size_t>(*buffer);
  v.src_offset = static_cast<std::size_t>(*offset);
  v.src_length = static_cast<std::size_t>(*length);
  v.stride = static_cast<std::size_t>(*stride);
  v.count = static_cast<std::size_t>(*count);
  v.mode = mf->first;
  v.filter = mf->second;
  if (auto r = check_layout(v, where); !r) return std::unexpected(r.error());
  const std::string bv_where = strfmt("{} bufferView {}", source, index);
  auto parent = uint_field(bv, "buffer", std::nullopt, bv_where);
  if (!parent) return std::unexpected(parent.error());
  if (*parent >= n_buffers)
    return fail(ErrorCode::out_of_bounds, bv_where, strfmt("buffer {} does not exist", *parent));
  auto parent_offset = uint_field(bv, "byteOffset", 0, bv_where);
  if (!parent_offset) return std::unexpected(parent_offset.error());
  auto parent_length = uint_field(bv, "byteLength", std::nullopt, bv_where);
  if (!parent_length) return std::unexpected(parent_length.error());
  if (bv.contains("byteStride")) {
    auto parent_stride = uint_field(bv, "byteStride", std::nullopt, bv_where);
    if (!parent_stride) return std::unexpected(parent_stride.error());
    if (*parent_stride != *stride) {
      return fail(ErrorCode::mismatch, where,
                  strfmt("byteStride {}, the bufferView's is {}", *stride, *parent_stride));
    }
  }
  const std::uint64_t decoded = *count * *stride;
  if (decoded != *parent_length) {
    return fail(ErrorCode::mismatch, where,
                strfmt("count {} * byteStride {} = {} bytes, the bufferView's byteLength is {}", *count,
                       *stride, decoded, *parent_length));
  }
  if (decoded > kMaxRatio * *length) {
    return fail(ErrorCode::decode, where,
                strfmt("{} decoded bytes cannot come from {} compressed bytes (at most {} to 1)", decoded,
                       *length, kMaxRatio));
  }
  if (*parent_offset > kMaxBytes) {
    return fail(ErrorCode::bad_value, bv_where, strfmt("byteOffset {} out of range", *parent_offset));
  }
  v.dst_buffer = static_cast<std::size_t>(*parent);
  v.dst_offset = static_cast<std::size_t>(*parent_offset);
  return v;
}

// What each buffer of the file is.
struct BufferRole {
  bool fallback = false;         // tagged `fallback: true`
  bool has_data = false;         // a uri, or the GLB's BIN chunk
  bool decode_target = false;    // receives decoded views
  std::uint64_t declared = 0;    // byteLength
  std::uint64_t end = 0;         // the end of its last decoded view
  std::uint64_t compressed = 0;  // the stream bytes of its decoded views
  std::size_t views = 0;
};

std::vector<BufferRole> buffer_roles(const json& doc, bool glb) {
  std::vector<BufferRole> roles;
  if (!doc.contains("buffers") || !doc["buffers"].is_array()) return roles;
  const json& buffers = doc["buffers"];
  roles.resize(buffers.size());
  for (std::size_t k = 0; k < buffers.size(); ++k) {
    const json& b = buffers[k];
    if (!b.is_object()) continue;
    if (const json* ext = extension_of(b); ext != nullptr && ext->is_object()) {
      const auto tag = ext->find("fallback");
      roles[k].fallback = tag != ext->end() && tag->is_boolean() && tag->get<bool>();
    }
    roles[k].has_data = b.contains("uri") || (glb && k == 0);
    if (b.contains("byteLength") && b["byteLength"].is_number_unsigned())
      roles[k].declared = b["byteLength"].get<std::uint64_t>();
  }
  return roles;
}

// Checks what refers to the fallback buffers once the plan is made: no plain bufferView may
// (its data would not exist), no stream may, and no image may use a decoded view (tinygltf
// decodes images while it parses, before the views are decoded).
Result<void> check_references(const json& doc, const std::vector<BufferRole>& roles,
                              const std::vector<CompressedView>& views, const std::string& source) {
  static const json kNone = json::array();
  const json& bvs = doc.contains("bufferViews") && doc["bufferViews"].is_array() ? doc["bufferViews"] : kNone;
  std::vector<bool> decoded_view(bvs.size(), false);
  for (const CompressedView& v : views) {
    decoded_view[v.view] = true;
    const BufferRole& src = roles[v.src_buffer];
    if (src.fallback || src.decode_target) {
      return fail(ErrorCode::bad_value, view_where(source, v.view),
                  strfmt("the stream is in buffer {}, a fallback buffer", v.src_buffer));
    }
    if (!src.has_data) {
      return fail(ErrorCode::bad_value, view_where(source, v.view),
                  strfmt("the stream is in buffer {}, which has no data (no uri, not the GLB's BIN chunk)",
                         v.src_buffer));
    }
  }
  for (std::size_t i = 0; i < bvs.size(); ++i) {
    if (decoded_view[i] || extension_of(bvs[i]) != nullptr || !bvs[i].is_object()) continue;
    const auto b = bvs[i].find("buffer");
    if (b == bvs[i].end() || !b->is_number_unsigned() || b->get<std::uint64_t>() >= roles.size()) continue;
    const BufferRole& r = roles[static_cast<std::size_t>(b->get<std::uint64_t>())];
    if (r.fallback || r.decode_target) {
      return fail(ErrorCode::bad_value, strfmt("{} bufferView {}", source, i),
                  strfmt("refers to buffer {}, which holds only decoded {} views, without the extension",
                         b->get<std::uint64_t>(), kExt));
    }
  }
  if (doc.contains("images") && doc["images"].is_array()) {
    for (std::size_t i = 0; i < doc["images"].size(); ++i) {
      const json& img = doc["images"][i];
      if (!img.is_object() || !img.contains("bufferView") || !img["bufferView"].is_number_unsigned())
        continue;
      const auto bv = img["bufferView"].get<std::uint64_t>();
      if (bv < decoded_view.size() && decoded_view[static_cast<std::size_t>(bv)]) {
        return fail(ErrorCode::unsupported, strfmt("{} image {}", source, i),
                    strfmt("its bufferView {} is {}-compressed", bv, kExt));
      }
    }
  }
  return {};
}

void remove_extension_name(json& doc, const char* list) {
  if (!doc.contains(list) || !doc[list].is_array()) return;
  json& names = doc[list];
  for (std::size_t i = names.size(); i-- > 0;) {
    if (names[i].is_string() && names[i].get<std::string>() == kExt) names.erase(i);
  }
  if (names.empty()) doc.erase(list);
}

// Decodes `v` from `src` (its stream) into `dst` (count * stride bytes, 4-byte aligned).
Result<void> decode_view(const CompressedView& v, const std::uint8_t* src, std::uint8_t* dst,
                         const std::string& source) {
  if (v.count == 0) return {};
  int rc = 0;
  switch (v.mode) {
    case Mode::attributes:
      rc = meshopt_decodeVertexBuffer(dst, v.count, v.stride, src, v.src_length);
      break;
    case Mode::triangles:
      rc = meshopt_decodeIndexBuffer(dst, v.count, v.stride, src, v.src_length);
      break;
    case Mode::indices:
      rc = meshopt_decodeIndexSequence(dst, v.count, v.stride, src, v.src_length);
      break;
  }
  if (rc != 0) {
    return fail(
        ErrorCode::decode, view_where(source, v.view),
        strfmt(
            "the {} stream of {} bytes does not decode into {} elements of {} bytes (meshoptimizer error {})",
            mode_name(v.mode), v.src_length, v.count, v.stride, rc));
  }
  switch (v.filter) {
    case Filter::none:
      break;
    case Filter::octahedral:
      meshopt_decodeFilterOct(dst, v.count, v.stride);
      break;
    case Filter::quaternion:
      meshopt_decodeFilterQuat(dst, v.count, v.stride);
      break;
    case Filter::exponential:
      meshopt_decodeFilterExp(dst, v.count, v.stride);
      break;
  }
  return {};
}

}  // namespace

Result<std::optional<MeshoptPlan>> plan_meshopt_views(std::span<const std::uint8_t> bytes,
                                                      const std::string& source) {
  const bool glb = is_glb(bytes);
  std::optional<GlbChunks> chunks;
  if (glb) {
    chunks = split_glb(bytes);
    if (!chunks) return std::nullopt;
  }
  const std::string_view text =
      glb ? chunks->json : std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  if (text.find(kExt) == std::string_view::npos) return std::nullopt;
  json doc = json::parse(text, nullptr, false);
  if (doc.is_discarded() || !doc.is_object()) return std::nullopt;

  std::vector<BufferRole> roles_storage = buffer_roles(doc, glb);
  std::vector<BufferRole>* roles = &roles_storage;
  MeshoptPlan plan;
  std::vector<std::size_t> uncompressed;  // compressed views read from their buffer's own data
  if (doc.contains("bufferViews") && doc["bufferViews"].is_array()) {
    const json& bvs = doc["bufferViews"];
    for (std::size_t i = 0; i < bvs.size(); ++i) {
      const json* ext = extension_of(bvs[i]);
      if (ext == nullptr) continue;
      auto v = parse_view(bvs[i], *ext, i, roles->size(), source);
      if (!v) return std::unexpected(v.error());
      BufferRole& dst = (*roles)[v->dst_buffer];
      if (dst.has_data && !dst.fallback) {
        uncompressed.push_back(i);
        continue;
      }
      if (v->dst_offset % 4 != 0) {
        return fail(ErrorCode::unsupported, view_where(source, i),
                    strfmt("byteOffset {} is not a multiple of 4", v->dst_offset));
      }
      const std::uint64_t end = std::uint64_t{v->dst_offset} + v->count * v->stride;
      if (end > dst.declared) {
        return fail(ErrorCode::out_of_bounds, strfmt("{} bufferView {}", source, i),
                    strfmt("bytes {}..{} lie outside buffer {}'s {} bytes", v->dst_offset, end, v->dst_buffer,
                           dst.declared));
      }
      dst.decode_target = true;
      dst.end = std::max(dst.end, end);
      dst.compressed += v->src_length;
      ++dst.views;
      plan.views.push_back(*v);
    }
  }
  if (auto r = check_references(doc, *roles, plan.views, source); !r) return std::unexpected(r.error());
  for (std::size_t k = 0; k < roles->size(); ++k) {
    const BufferRole& r = (*roles)[k];
    if (!r.decode_target) continue;
    if (r.end > kMaxRatio * r.compressed + kPaddingPerView * r.views) {
      return fail(
          ErrorCode::decode, strfmt("{} buffer {}", source, k),
          strfmt("its views end at byte {}, more than {} compressed bytes decode to", r.end, r.compressed));
    }
    plan.fallback_sizes.emplace_back(k, static_cast<std::size_t>(r.end));
  }
  // The rewrite: no extension on the views, 1-byte placeholders for the fallback buffers.
  for (const CompressedView& v : plan.views) erase_extension(doc["bufferViews"][v.view]);
  for (std::size_t i : uncompressed) erase_extension(doc["bufferViews"][i]);
  for (std::size_t k = 0; k < roles->size(); ++k) {
    const BufferRole& r = (*roles)[k];
    if (!r.decode_target && !r.fallback) continue;
    json& b = doc["buffers"][k];
    erase_extension(b);
    b["byteLength"] = 1;
    b["uri"] = kPlaceholderUri;
  }
  remove_extension_name(doc, "extensionsUsed");
  remove_extension_name(doc, "extensionsRequired");
  std::string out = doc.dump();
  if (!glb) {
    plan.file.assign(out.begin(), out.end());
  } else {
    std::size_t bin_start = 0;
    plan.file = write_glb(std::move(out), chunks->bin, chunks->has_bin ? chunks->bin.size() : 0, bin_start);
  }
  return plan;
}

Result<void> decode_meshopt_views(const MeshoptPlan& plan, tinygltf::Model& model,
                                  const std::string& source) {
  std::map<std::size_t, std::vector<unsigned char>> decoded;
  for (const auto& [buffer, size] : plan.fallback_sizes) decoded[buffer].resize(size);
  for (const CompressedView& v : plan.views) {
    if (v.src_buffer >= model.buffers.size() || v.dst_buffer >= model.buffers.size()) {
      return fail(ErrorCode::out_of_bounds, view_where(source, v.view),
                  "its buffers are not in the parsed file");
    }
    const std::vector<unsigned char>& src = model.buffers[v.src_buffer].data;
    if (v.src_offset > src.size() || v.src_length > src.size() - v.src_offset) {
      return fail(ErrorCode::out_of_bounds, view_where(source, v.view),
                  strfmt("compressed bytes {}..{} lie outside buffer {}'s {} bytes", v.src_offset,
                         v.src_offset + v.src_length, v.src_buffer, src.size()));
    }
    std::vector<unsigned char>& dst = decoded[v.dst_buffer];
    if (auto r = decode_view(v, src.data() + v.src_offset, dst.data() + v.dst_offset, source); !r) {
      return std::unexpected(r.error());
    }
  }
  for (auto& [buffer, data] : decoded) model.buffers[buffer].data = std::move(data);
  return {};
}

}  // namespace signcom::render::detail
