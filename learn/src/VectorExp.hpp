#pragma once
// exp of arrays of doubles for the learner's hot loops: AVX2 + FMA where the CPU has them (four
// lanes; Cody-Waite reduction by ln 2, degree-11 Taylor polynomial, |relative error| < 2e-15),
// std::exp otherwise. Inputs are clamped to [-708, 709] (exp(-708) = 3e-308: effectively 0).
#include <cstddef>

namespace latnav::learn::detail {

//! out[i] = exp(x[i]) for i < n; out may be x.
void expArray(const double* x, double* out, std::size_t n);
//! The scalar path (for tests).
void expArrayScalar(const double* x, double* out, std::size_t n);
//! Whether expArray uses the AVX2 path on this CPU.
bool expArrayVectorised();

}  // namespace latnav::learn::detail
