// io/binary_archive.hpp — field-by-field binary archives for checkpointed state.
//
// Promise: ArchiveWriter appends each value's bytes in host order with no padding (so
// equal states give equal bytes): arithmetic values as themselves, strings and vectors
// as a uint64 count followed by the elements, Eigen fixed-size vectors/matrices as their
// coefficients, quaternions as coeffs() (x, y, z, w). ArchiveReader reads the same layout
// back with bounds checks and never allocates more than the remaining input could hold;
// a truncated or inconsistent buffer throws InputError naming `what` (e.g. "engine
// state") and the offset. The same visit(ar, value) function serves both directions
// (`Ar::reading` tells which), so writer and reader cannot drift apart.
// Used by the engine state (engine/simulation_state.cpp) and the lab-test controller
// state in checkpoints (lab_tests/run_state.cpp). The file container around these bytes
// (magic, version, CRC) is io/checkpoint's job.
#pragma once

#include <fmt/format.h>

#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

#include "arenite/io/errors.hpp"

namespace arenite::io {

namespace archive_detail {
template <class T>
concept EigenFixed = requires(T v) {
  { T::RowsAtCompileTime } -> std::convertible_to<int>;
  { T::ColsAtCompileTime } -> std::convertible_to<int>;
  v.data();
}
&&(T::RowsAtCompileTime > 0) && (T::ColsAtCompileTime > 0);
template <class T>
concept EigenQuaternion = requires(T v) {
  v.coeffs().data();
  v.w();
};
}  // namespace archive_detail

class ArchiveWriter {
 public:
  std::vector<unsigned char> bytes;
  static constexpr bool reading = false;

  template <class T>
  void raw(const T* p, std::size_t n) {
    static_assert(std::is_trivially_copyable_v<T>);
    const auto* b = reinterpret_cast<const unsigned char*>(p);
    bytes.insert(bytes.end(), b, b + n * sizeof(T));
  }
  template <class T>
  void operator()(T& v) {
    if constexpr (std::is_arithmetic_v<T>) {
      raw(&v, 1);
    } else if constexpr (std::is_enum_v<T>) {
      auto u = static_cast<std::underlying_type_t<T>>(v);
      raw(&u, 1);
    } else if constexpr (std::is_same_v<T, std::string>) {
      std::uint64_t n = v.size();
      raw(&n, 1);
      raw(v.data(), v.size());
    } else if constexpr (archive_detail::EigenQuaternion<T>) {
      raw(v.coeffs().data(), 4);
    } else if constexpr (archive_detail::EigenFixed<T>) {
      raw(v.data(), static_cast<std::size_t>(T::RowsAtCompileTime * T::ColsAtCompileTime));
    } else {
      static_assert(sizeof(T) == 0, "unsupported scalar type: write a visit() for it");
    }
  }
  template <class T>
  void operator()(std::vector<T>& v) {
    std::uint64_t n = v.size();
    raw(&n, 1);
    if constexpr (std::is_arithmetic_v<T>) {
      raw(v.data(), v.size());
    } else {
      for (auto& x : v) (*this)(x);
    }
  }
};

class ArchiveReader {
 public:
  static constexpr bool reading = true;
  /// `what` names the state in messages ("engine state", "lab-test state").
  ArchiveReader(const unsigned char* data, std::size_t size, std::string what)
      : data_(data), size_(size), what_(std::move(what)) {}

  template <class T>
  void raw(T* p, std::size_t n) {
    const std::size_t want = n * sizeof(T);
    if (n > size_ || want > size_ - at_) {
      throw InputError(fmt::format("{} truncated: needs {} more bytes at offset {} of {}", what_,
                                   want, at_, size_));
    }
    if (want != 0) std::memcpy(p, data_ + at_, want);
    at_ += want;
  }
  template <class T>
  void operator()(T& v) {
    if constexpr (std::is_arithmetic_v<T>) {
      raw(&v, 1);
    } else if constexpr (std::is_enum_v<T>) {
      std::underlying_type_t<T> u{};
      raw(&u, 1);
      v = static_cast<T>(u);
    } else if constexpr (std::is_same_v<T, std::string>) {
      std::uint64_t n = 0;
      raw(&n, 1);
      check_count(n, 1);
      v.resize(n);
      raw(v.data(), n);
    } else if constexpr (archive_detail::EigenQuaternion<T>) {
      raw(v.coeffs().data(), 4);
    } else if constexpr (archive_detail::EigenFixed<T>) {
      raw(v.data(), static_cast<std::size_t>(T::RowsAtCompileTime * T::ColsAtCompileTime));
    } else {
      static_assert(sizeof(T) == 0, "unsupported scalar type: write a visit() for it");
    }
  }
  template <class T>
  void operator()(std::vector<T>& v) {
    std::uint64_t n = 0;
    raw(&n, 1);
    check_count(n, 1);
    v.resize(n);
    if constexpr (std::is_arithmetic_v<T>) {
      raw(v.data(), v.size());
    } else {
      for (auto& x : v) (*this)(x);
    }
  }
  /// A count of elements each at least `min_bytes_each` long must fit in what is left.
  void check_count(std::uint64_t n, std::size_t min_bytes_each) const {
    if (n > (size_ - at_) / min_bytes_each) {
      throw InputError(
          fmt::format("{} corrupt: a count of {} at offset {} exceeds the remaining {} bytes",
                      what_, n, at_, size_ - at_));
    }
  }
  bool done() const { return at_ == size_; }
  std::size_t offset() const { return at_; }
  const std::string& what() const { return what_; }

 private:
  const unsigned char* data_;
  std::size_t size_;
  std::string what_;
  std::size_t at_ = 0;
};

/// A vector of structs: the count, then each element through `visit_element(element)`
/// (the struct's own visit). Reading refuses a count that the remaining bytes could not
/// hold at `min_bytes_each` per element, before allocating.
template <class Ar, class T, class Visit>
void visit_vector(Ar& ar, std::vector<T>& v, std::size_t min_bytes_each, Visit&& visit_element) {
  std::uint64_t n = v.size();
  ar(n);
  if constexpr (Ar::reading) {
    ar.check_count(n, min_bytes_each);
    v.resize(n);
  }
  for (auto& x : v) visit_element(x);
}

}  // namespace arenite::io
