#include "accessor.h"

#include <algorithm>
#include <cstring>
#include <limits>
#include <type_traits>

#include "signcom/core/strfmt.h"

namespace signcom::render::detail {
namespace {

int component_bytes(int component_type) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
      return 2;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT:
      return 4;
    default:
      return 0;
  }
}

template <class T>
T load(const unsigned char* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

// One stored component `v` as a float: normalised integers by glTF's rule (computed in double,
// then rounded once), others as their value.
template <class T>
float to_float(T v, bool normalized) {
  if constexpr (std::is_same_v<T, float>) {
    return v;
  } else if constexpr (std::is_same_v<T, std::uint32_t>) {
    return static_cast<float>(v);
  } else if constexpr (std::is_signed_v<T>) {
    constexpr double kMax = std::numeric_limits<T>::max();
    return normalized ? static_cast<float>(std::max(v / kMax, -1.0)) : static_cast<float>(v);
  } else {
    constexpr double kMax = std::numeric_limits<T>::max();
    return normalized ? static_cast<float>(v / kMax) : static_cast<float>(v);
  }
}

// Accessor `index`, validated: where its elements and sparse substitutions lie.
struct Layout {
  const tinygltf::Accessor* acc = nullptr;
  std::string where;
  std::size_t count = 0;
  int comps = 0;
  int cbytes = 0;
  std::size_t stride = 0;
  const unsigned char* base = nullptr;  // nullptr: no bufferView (all zeros before sparse)
  std::size_t sparse_count = 0;
  int sparse_index_type = 0;
  const unsigned char* sparse_indices = nullptr;
  const unsigned char* sparse_values = nullptr;
};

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
                  strfmt("{} elements of {} bytes (stride {}) from offset {} need {} bytes, the view has {}",
                         count, elem_bytes, stride, offset, last, bv.byteLength));
    }
  }
  return data.data() + bv.byteOffset + offset;
}

Result<Layout> layout(const tinygltf::Model& model, int index, int want_components, const std::string& what) {
  if (index < 0 || static_cast<std::size_t>(index) >= model.accessors.size()) {
    return fail(ErrorCode::out_of_bounds, what, strfmt("accessor {} does not exist", index));
  }
  Layout l;
  l.acc = &model.accessors[static_cast<std::size_t>(index)];
  const tinygltf::Accessor& acc = *l.acc;
  l.where = strfmt("{} (accessor {})", what, index);
  l.comps = type_components(acc.type);
  l.cbytes = component_bytes(acc.componentType);
  if (l.comps == 0 || l.cbytes == 0) {
    return fail(
        ErrorCode::unsupported, l.where,
        strfmt("type {} / componentType {} is not a glTF accessor type", acc.type, acc.componentType));
  }
  if (want_components > 0 && l.comps != want_components) {
    return fail(ErrorCode::bad_value, l.where,
                strfmt("has {} components per element, expected {}", l.comps, want_components));
  }
  constexpr std::size_t kMaxCount = std::size_t{1} << 26;
  if (acc.count > kMaxCount) {
    return fail(ErrorCode::bad_value, l.where, strfmt("count {} exceeds {}", acc.count, kMaxCount));
  }
  l.count = acc.count;
  const std::size_t elem = static_cast<std::size_t>(l.comps * l.cbytes);
  l.stride = elem;
  if (acc.bufferView >= 0) {
    if (static_cast<std::size_t>(acc.bufferView) < model.bufferViews.size()) {
      const std::size_t s = model.bufferViews[static_cast<std::size_t>(acc.bufferView)].byteStride;
      if (s != 0) {
        if (s < elem || s > 252) {
          return fail(ErrorCode::bad_value, l.where,
                      strfmt("byteStride {} outside [element size {}, 252]", s, elem));
        }
        l.stride = s;
      }
    }
    auto base = view_range(model, acc.bufferView, acc.byteOffset, acc.count, elem, l.stride, l.where);
    if (!base) return std::unexpected(base.error());
    l.base = *base;
  }
  if (acc.sparse.isSparse) {
    const auto& sp = acc.sparse;
    l.sparse_count = static_cast<std::size_t>(std::max(sp.count, 0));
    if (l.sparse_count > acc.count) {
      return fail(ErrorCode::bad_value, l.where,
                  strfmt("sparse.count {} exceeds count {}", sp.count, acc.count));
    }
    l.sparse_index_type = sp.indices.componentType;
    const int icbytes = component_bytes(l.sparse_index_type);
    if (icbytes == 0 || l.sparse_index_type == TINYGLTF_COMPONENT_TYPE_FLOAT ||
        l.sparse_index_type == TINYGLTF_COMPONENT_TYPE_BYTE ||
        l.sparse_index_type == TINYGLTF_COMPONENT_TYPE_SHORT) {
      return fail(
          ErrorCode::unsupported, l.where,
          strfmt("sparse.indices componentType {} is not an unsigned integer type", l.sparse_index_type));
    }
    auto ib = view_range(model, sp.indices.bufferView, static_cast<std::size_t>(sp.indices.byteOffset),
                         l.sparse_count, static_cast<std::size_t>(icbytes), static_cast<std::size_t>(icbytes),
                         l.where + " sparse.indices");
    if (!ib) return std::unexpected(ib.error());
    auto vb = view_range(model, sp.values.bufferView, static_cast<std::size_t>(sp.values.byteOffset),
                         l.sparse_count, elem, elem, l.where + " sparse.values");
    if (!vb) return std::unexpected(vb.error());
    l.sparse_indices = *ib;
    l.sparse_values = *vb;
  }
  return l;
}

// Calls store(element, component, value) for every component of `count` elements at `base`
// (elements `stride` bytes apart) stored as `T`, converted by `convert`.
template <class T, class Convert, class Store>
void each_value(const unsigned char* base, std::size_t count, int comps, std::size_t stride, Convert convert,
                Store& store) {
  for (std::size_t i = 0; i < count; ++i) {
    const unsigned char* e = base + i * stride;
    for (int c = 0; c < comps; ++c)
      store(i, c, convert(load<T>(e + static_cast<std::size_t>(c) * sizeof(T))));
  }
}

// Reads the validated accessor `l` through store(element, component, value): Out is float
// (normalisation applied) or std::uint32_t (plain integer values). Elements without a view are
// zeros; sparse substitutions follow.
template <class Out, class Store>
Result<void> read(const Layout& l, Store&& store) {
  const bool normalized = l.acc->normalized;
  auto dense = [&](const unsigned char* base, std::size_t count, std::size_t stride, auto&& sink) {
    auto conv = [normalized](auto v) -> Out {
      if constexpr (std::is_same_v<Out, float>) {
        return to_float(v, normalized);
      } else {
        return static_cast<Out>(v);
      }
    };
    switch (l.acc->componentType) {
      case TINYGLTF_COMPONENT_TYPE_BYTE:
        each_value<std::int8_t>(base, count, l.comps, stride, conv, sink);
        break;
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
        each_value<std::uint8_t>(base, count, l.comps, stride, conv, sink);
        break;
      case TINYGLTF_COMPONENT_TYPE_SHORT:
        each_value<std::int16_t>(base, count, l.comps, stride, conv, sink);
        break;
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
        each_value<std::uint16_t>(base, count, l.comps, stride, conv, sink);
        break;
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
        each_value<std::uint32_t>(base, count, l.comps, stride, conv, sink);
        break;
      default:
        each_value<float>(base, count, l.comps, stride, conv, sink);
        break;
    }
  };
  if (l.base != nullptr) {
    dense(l.base, l.count, l.stride, store);
  } else {
    for (std::size_t i = 0; i < l.count; ++i)
      for (int c = 0; c < l.comps; ++c) store(i, c, Out{0});
  }
  if (l.sparse_count == 0) return {};
  std::vector<std::uint32_t> targets(l.sparse_count);
  auto index_sink = [&](std::size_t i, int, std::uint32_t v) { targets[i] = v; };
  switch (l.sparse_index_type) {
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      each_value<std::uint8_t>(
          l.sparse_indices, l.sparse_count, 1, 1, [](auto v) { return std::uint32_t{v}; }, index_sink);
      break;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
      each_value<std::uint16_t>(
          l.sparse_indices, l.sparse_count, 1, 2, [](auto v) { return std::uint32_t{v}; }, index_sink);
      break;
    default:
      each_value<std::uint32_t>(
          l.sparse_indices, l.sparse_count, 1, 4, [](auto v) { return v; }, index_sink);
      break;
  }
  for (std::uint32_t t : targets) {
    if (t >= l.count) {
      return fail(ErrorCode::out_of_bounds, l.where,
                  strfmt("sparse index {} is outside the accessor's {} elements", t, l.count));
    }
  }
  auto substitute = [&](std::size_t i, int c, Out v) { store(targets[i], c, v); };
  dense(l.sparse_values, l.sparse_count, static_cast<std::size_t>(l.comps * l.cbytes), substitute);
  return {};
}

template <int N>
Result<void> read_vecs(const tinygltf::Model& model, int index, std::span<glm::vec<N, float>> out,
                       const std::string& what) {
  auto l = layout(model, index, N, what);
  if (!l) return std::unexpected(l.error());
  if (l->count != out.size()) {
    return fail(ErrorCode::mismatch, what, strfmt("has {} elements, POSITION has {}", l->count, out.size()));
  }
  return read<float>(*l, [&](std::size_t i, int c, float v) { out[i][c] = v; });
}

}  // namespace

int type_components(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR:
      return 1;
    case TINYGLTF_TYPE_VEC2:
      return 2;
    case TINYGLTF_TYPE_VEC3:
      return 3;
    case TINYGLTF_TYPE_VEC4:
      return 4;
    case TINYGLTF_TYPE_MAT2:
      return 4;
    case TINYGLTF_TYPE_MAT3:
      return 9;
    case TINYGLTF_TYPE_MAT4:
      return 16;
    default:
      return 0;
  }
}

Result<std::vector<float>> read_floats(const tinygltf::Model& model, int index, int want_components,
                                       const std::string& what) {
  auto l = layout(model, index, want_components, what);
  if (!l) return std::unexpected(l.error());
  const auto comps = static_cast<std::size_t>(l->comps);
  std::vector<float> out(l->count * comps);
  auto r = read<float>(
      *l, [&](std::size_t i, int c, float v) { out[i * comps + static_cast<std::size_t>(c)] = v; });
  if (!r) return std::unexpected(r.error());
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
  auto l = layout(model, index, want_components, what);
  if (!l) return std::unexpected(l.error());
  const auto comps = static_cast<std::size_t>(l->comps);
  std::vector<std::uint32_t> out(l->count * comps);
  auto r = read<std::uint32_t>(
      *l, [&](std::size_t i, int c, std::uint32_t v) { out[i * comps + static_cast<std::size_t>(c)] = v; });
  if (!r) return std::unexpected(r.error());
  return out;
}

Result<void> read_vecs_into(const tinygltf::Model& model, int index, std::span<glm::vec2> out,
                            const std::string& what) {
  return read_vecs<2>(model, index, out, what);
}
Result<void> read_vecs_into(const tinygltf::Model& model, int index, std::span<glm::vec3> out,
                            const std::string& what) {
  return read_vecs<3>(model, index, out, what);
}
Result<void> read_vecs_into(const tinygltf::Model& model, int index, std::span<glm::vec4> out,
                            const std::string& what) {
  return read_vecs<4>(model, index, out, what);
}

}  // namespace signcom::render::detail
