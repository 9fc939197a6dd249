#pragma once
// The iteration order of CPython 3 sets of small non-negative integers.
//
// The official VAREN checkpoint stores the decoder rows of muscle i in the order of
// `list(set(muscle_part_vertices) & set(numpy.where(muscle_labels == i)[0]))` as CPython
// computed it (FORMATS.md section 2). That order is not ascending: it is the slot order of
// CPython's open-addressing set table. This file replays CPython's algorithm exactly
// (Objects/setobject.c since 3.7): hash(n) = n, a table of 8 slots to start, each probe looks at
// the slot and the LINEAR_PROBES = 9 following ones before perturbing
// (i = 5 i + 1 + perturb, perturb >>= 5), growth when fill * 5 >= mask * 3 to the smallest power
// of two above 4 * used (2 * used above 50000 elements) with reinsertion in slot order, and
// intersection iterating the smaller operand (the right one on a tie) into a new set.
//
// Values must be in [0, 2^61 - 1) (where CPython's integer hash is the identity); others throw
// varen::Error.

#include <cstdint>
#include <vector>

namespace varen::model {

// The order of `list(set(values))`, `values` inserted in sequence (duplicates allowed).
std::vector<std::int64_t> cpython_set_order(const std::vector<std::int64_t>& values);

// The order of `list(set(a) & set(b))`.
std::vector<std::int64_t> cpython_set_intersection_order(const std::vector<std::int64_t>& a,
                                                         const std::vector<std::int64_t>& b);

}  // namespace varen::model
