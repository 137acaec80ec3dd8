#include "accessor.h"

#include <cstring>
#include "signcom/core/strfmt.h"

namespace signcom::render::detail {
namespace {

int component_bytes(int component_type) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return 4;
    default: return 0;
  }
}

// One component at `p` as a double, normalised when asked.
double load_component(const unsigned char* p, int component_type, bool normalized) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      std::int8_t v;
      std::memcpy(&v, p, 1);
      return normalized ? std::max(v / 127.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return normalized ? p[0] / 255.0 : p[0];
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      std::int16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? std::max(v / 32767.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      std::uint16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? v / 65535.0 : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
      std::uint32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
    default: {
      float v;
      std::memcpy(&v, p, 4);
      return v;
    }
  }
}

// Checks that `count` elements of `elem_bytes` at `offset` with `stride` fit in bufferView `view`
// and returns a pointer to the first byte.
Result<const unsigned char*> view_range(const tinygltf::Model& model, int view, std::size_t offset,
                                        std::size_t count, std::size_t elem_bytes, std::size_t stride,
                                        const std::string& what) {
  if (view < 0 || static_cast<std::size_t>(view) >= model.bufferViews.size()) {
    return fail(ErrorCode::out_of_bounds, what, strfmt("bufferView {} does not exist", view));
  }
  const tinygltf::BufferView& bv = model.bufferViews[static_cast<std::size_t>(view)];
  if (bv.buffer < 0 || static_cast<std::size_t>(bv.buffer) >= model.buffers.size()) {
    return fail(ErrorCode::out_of_bounds, what, strfmt("buffer {} does not exist", bv.buffer));
  }
  const std::vector<unsigned char>& data = model.buffers[static_cast<std::size_t>(bv.buffer)].data;
  if (bv.byteOffset > data.size() || bv.byteLength > data.size() - bv.byteOffset) {
    return fail(ErrorCode::out_of_bounds, what,
                strfmt("bufferView {} spans bytes {}..{} of a {}-byte buffer", view, bv.byteOffset,
                            bv.byteOffset + bv.byteLength, data.size()));
  }
  if (count > 0) {
    const std::size_t last = offset + (count - 1) * stride + elem_bytes;
    if (offset > bv.byteLength || stride > 256 || last > bv.byteLength) {
      return fail(ErrorCode::out_of_bounds, what,
                  strfmt("{} elements of {} bytes (stride {}) from offset {} need {} bytes, the view "
                              "has {}",
                              count, elem_bytes, stride, offset, last, bv.byteLength));
    }
  }
  return data.data() + bv.byteOffset + offset;
}

// Reads an accessor into doubles (count * components), sparse included.
Result<std::vector<double>> read_values(const tinygltf::Model& model, int index, int want_components,
                                        const std::string& what) {
  if (index < 0 || static_cast<std::size_t>(index) >= model.accessors.size()) {
    return fail(ErrorCode::out_of_bounds, what, strfmt("accessor {} does not exist", index));
  }
  const tinygltf::Accessor& acc = model.accessors[static_cast<std::size_t>(index)];
  const std::string where = strfmt("{} (accessor {})", what, index);
  const int comps = type_components(acc.type);
  const int cbytes = component_bytes(acc.componentType);
  if (comps == 0 || cbytes == 0) {
    return fail(ErrorCode::unsupported, where,
                strfmt("type {} / componentType {} is not a glTF accessor type", acc.type,
                            acc.componentType));
  }
  if (want_components > 0 && comps != want_components) {
    return fail(ErrorCode::bad_value, where,
                strfmt("has {} components per element, expected {}", comps, want_components));
  }
  constexpr std::size_t kMaxCount = std::size_t{1} << 26;
  if (acc.count > kMaxCount) {
    return fail(ErrorCode::bad_value, where, strfmt("count {} exceeds {}", acc.count, kMaxCount));
  }
  const std::size_t n = acc.count * static_cast<std::size_t>(comps);
  std::vector<double> out(n, 0.0);
  const std::size_t elem = static_cast<std::size_t>(comps * cbytes);
  if (acc.bufferView >= 0) {
    std::size_t stride = elem;
    const auto& bv = model.bufferViews.size() > static_cast<std::size_t>(acc.bufferView)
                         ? model.bufferViews[static_cast<std::size_t>(acc.bufferView)]
                         : tinygltf::BufferView{};
    if (bv.byteStride != 0) {
      if (bv.byteStride < elem || bv.byteStride > 252) {
        return fail(ErrorCode::bad_value, where,
                    strfmt("byteStride {} outside [element size {}, 252]", bv.byteStride, elem));
      }
      stride = bv.byteStride;
    }
    auto base = view_range(model, acc.bufferView, acc.byteOffset, acc.count, elem, stride, where);
    if (!base) return std::unexpected(base.error());
    for (std::size_t i = 0; i < acc.count; ++i) {
      for (int c = 0; c < comps; ++c) {
        out[i * comps + c] = load_component(*base + i * stride + c * cbytes, acc.componentType, acc.normalized);
      }
    }
  }
  if (acc.sparse.isSparse) {
    const auto& sp = acc.sparse;
    const std::size_t sc = static_cast<std::size_t>(std::max(sp.count, 0));
    if (sc > acc.count) {
      return fail(ErrorCode::bad_value, where,
                  strfmt("sparse.count {} exceeds count {}", sp.count, acc.count));
    }
    const int icbytes = component_bytes(sp.indices.componentType);
    if (icbytes == 0 || sp.indices.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT ||
        sp.indices.componentType == TINYGLTF_COMPONENT_TYPE_BYTE ||
        sp.indices.componentType == TINYGLTF_COMPONENT_TYPE_SHORT) {
      return fail(ErrorCode::unsupported, where,
                  strfmt("sparse.indices componentType {} is not an unsigned integer type",
                              sp.indices.componentType));
    }
    auto ib = view_range(model, sp.indices.bufferView, static_cast<std::size_t>(sp.indices.byteOffset), sc,
                         static_cast<std::size_t>(icbytes), static_cast<std::size_t>(icbytes), where + " sparse.indices");
    if (!ib) return std::unexpected(ib.error());
    auto vb = view_range(model, sp.values.bufferView, static_cast<std::size_t>(sp.values.byteOffset), sc, elem,
                         elem, where + " sparse.values");
    if (!vb) return std::unexpected(vb.error());
    for (std::size_t i = 0; i < sc; ++i) {
      const auto target =
          static_cast<std::size_t>(load_component(*ib + i * icbytes, sp.indices.componentType, false));
      if (target >= acc.count) {
        return fail(ErrorCode::out_of_bounds, where,
                    strfmt("sparse index {} is outside the accessor's {} elements", target, acc.count));
      }
      for (int c = 0; c < comps; ++c) {
        out[target * comps + c] = load_component(*vb + i * elem + c * cbytes, acc.componentType, acc.normalized);
      }
    }
  }
  return out;
}

}  // namespace

int type_components(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR: return 1;
    case TINYGLTF_TYPE_VEC2: return 2;
    case TINYGLTF_TYPE_VEC3: return 3;
    case TINYGLTF_TYPE_VEC4: return 4;
    case TINYGLTF_TYPE_MAT2: return 4;
    case TINYGLTF_TYPE_MAT3: return 9;
    case TINYGLTF_TYPE_MAT4: return 16;
    default: return 0;
  }
}

Result<std::vector<float>> read_floats(const tinygltf::Model& model, int index, int want_components,
                                       const std::string& what) {
  auto v = read_values(model, index, want_components, what);
  if (!v) return std::unexpected(v.error());
  std::vector<float> out(v->size());
  for (std::size_t i = 0; i < v->size(); ++i) out[i] = static_cast<float>((*v)[i]);
  return out;
}

Result<std::vector<std::uint32_t>> read_uints(const tinygltf::Model& model, int index, int want_components,
                                              const std::string& what) {
  if (index >= 0 && static_cast<std::size_t>(index) < model.accessors.size()) {
    const int ct = model.accessors[static_cast<std::size_t>(index)].componentType;
    if (ct != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && ct != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
        ct != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT) {
      return fail(ErrorCode::unsupported, strfmt("{} (accessor {})", what, index),
                  strfmt("componentType {} where an unsigned integer type is required", ct));
    }
  }
  auto v = read_values(model, index, want_components, what);
  if (!v) return std::unexpected(v.error());
  std::vector<std::uint32_t> out(v->size());
  for (std::size_t i = 0; i < v->size(); ++i) out[i] = static_cast<std::uint32_t>((*v)[i]);
  return out;
}

}  // namespace signcom::render::detail
