#pragma once
// NumPy's .npy format (https://numpy.org/doc/stable/reference/generated/numpy.lib.format.html):
// the magic "\x93NUMPY", a version byte pair, a Python-literal header dict with `descr`,
// `fortran_order` and `shape`, then the raw elements.

#include <string>

#include "varen/model/io/ndarray.h"

namespace varen {

// Parses .npy bytes (format versions 1.0, 2.0 and 3.0). Accepted descr: <f4 <f8 <i4 <i8 |b1
// |u1 <U{n}, with any of the byte-order marks '<', '=', '|' and '>' (big-endian data is
// byte-swapped on read). Fortran-order data is reordered to C order. `file` and `key` name the
// array in errors: a bad magic or header, another dtype (the message quotes its descr), a
// negative or overflowing shape, or a data size that differs from the header's shape.
NdArray parse_npy(const std::string& bytes, const std::string& file = "", const std::string& key = "");

// Serializes `array` as .npy bytes: version 1.0 (2.0 when the header needs it), C order,
// little-endian, header padded so the data starts at a multiple of 64 bytes, as NumPy does.
// Throws varen::Error when the data size does not match the shape.
std::string serialize_npy(const NdArray& array);

}  // namespace varen
