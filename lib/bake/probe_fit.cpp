// SPDX-License-Identifier: AGPL-3.0-or-later
#include "bake/probe_fit.h"

#include <algorithm>
#include <cmath>

#include "core/parallel.h"

namespace probebake {
namespace {

constexpr double kTolerance = 1e-7;  // relative residual, far below any estimate's noise
constexpr uint32_t kMaxIterations = 2000;

// The normal matrix in compressed rows; entries of a row by column, each summed in the order
// of the observations that add to it.
struct SparseMatrix {
  std::vector<size_t> row_begin;  // per row, then one past the end
  std::vector<uint32_t> column;
  std::vector<double> value;
  std::vector<double> diagonal;

  void multiply(const std::vector<double>& x, std::vector<double>* y) const {
    for (size_t r = 0; r + 1 < row_begin.size(); ++r) {
      double s = 0;
      for (size_t k = row_begin[r]; k < row_begin[r + 1]; ++k) s += value[k] * x[column[k]];
      (*y)[r] = s;
    }
  }
};

SparseMatrix normalMatrix(const std::vector<double>& own_confidence,
                          const std::vector<FitObservation>& observations) {
  const size_t n = own_confidence.size();
  struct Entry {
    uint32_t row, col;
    double value;
  };
  std::vector<Entry> entries;
  for (size_t i = 0; i < n; ++i) entries.push_back({uint32_t(i), uint32_t(i), own_confidence[i]});
  for (const FitObservation& o : observations) {
    if (!(o.confidence > 0)) continue;
    for (uint32_t a = 0; a < o.count; ++a)
      for (uint32_t b = 0; b < o.count; ++b)
        entries.push_back({o.probes[a], o.probes[b],
                           o.confidence * double(o.weights[a]) * double(o.weights[b])});
  }
  // Stable: equal entries keep the observations' order, so every sum has one order.
  std::stable_sort(entries.begin(), entries.end(), [](const Entry& x, const Entry& y) {
    return x.row != y.row ? x.row < y.row : x.col < y.col;
  });
  SparseMatrix m;
  m.row_begin.assign(n + 1, 0);
  m.diagonal.assign(n, 0.0);
  for (size_t k = 0; k < entries.size(); ++k) {
    const Entry& e = entries[k];
    if (k > 0 && entries[k - 1].row == e.row && entries[k - 1].col == e.col) {
      m.value.back() += e.value;
    } else {
      m.column.push_back(e.col);
      m.value.push_back(e.value);
      ++m.row_begin[e.row + 1];
    }
  }
  for (size_t r = 0; r < n; ++r) m.row_begin[r + 1] += m.row_begin[r];
  for (size_t r = 0; r < n; ++r)
    for (size_t k = m.row_begin[r]; k < m.row_begin[r + 1]; ++k)
      if (m.column[k] == r) m.diagonal[r] = m.value[k];
  return m;
}

double dot(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0;
  for (size_t i = 0; i < a.size(); ++i) s += a[i] * b[i];
  return s;
}

// Solves m x = rhs from x (its start); returns the iterations and sets the relative residual.
uint32_t conjugateGradients(const SparseMatrix& m, const std::vector<double>& rhs,
                            std::vector<double>* x, double* relative_residual) {
  const size_t n = rhs.size();
  std::vector<double> r(n), z(n), p(n), q(n);
  m.multiply(*x, &q);
  for (size_t i = 0; i < n; ++i) r[i] = rhs[i] - q[i];
  const double norm = std::sqrt(dot(rhs, rhs));
  *relative_residual = 0;
  if (!(norm > 0)) return 0;
  for (size_t i = 0; i < n; ++i) z[i] = r[i] / m.diagonal[i];
  p = z;
  double rz = dot(r, z);
  uint32_t it = 0;
  for (; it < kMaxIterations; ++it) {
    *relative_residual = std::sqrt(dot(r, r)) / norm;
    if (*relative_residual <= kTolerance) break;
    m.multiply(p, &q);
    const double pq = dot(p, q);
    if (!(pq > 0)) break;
    const double alpha = rz / pq;
    for (size_t i = 0; i < n; ++i) {
      (*x)[i] += alpha * p[i];
      r[i] -= alpha * q[i];
    }
    for (size_t i = 0; i < n; ++i) z[i] = r[i] / m.diagonal[i];
    const double rz_next = dot(r, z);
    const double beta = rz_next / rz;
    rz = rz_next;
    for (size_t i = 0; i < n; ++i) p[i] = z[i] + beta * p[i];
  }
  return it;
}

double misfit(const std::vector<ShRgb>& values, const std::vector<FitObservation>& observations) {
  double s = 0;
  for (const FitObservation& o : observations) {
    if (!(o.confidence > 0)) continue;
    for (int k = 0; k < kShFloats; ++k) {
      double v = -double(o.sh[size_t(k)]);
      for (uint32_t a = 0; a < o.count; ++a) v += double(o.weights[a]) * double(values[o.probes[a]][size_t(k)]);
      s += o.confidence * v * v;
    }
  }
  return s;
}

}  // namespace

double meanVariance(const ShRgb& stderr_sh) {
  double s2 = 0;
  for (float s : stderr_sh) s2 += double(s) * double(s);
  return s2 / double(kShFloats);
}

double fitConfidence(double variance, double brightness) {
  const double model = kModelError * brightness;
  const double v = variance + model * model;
  return v > 0 ? 1.0 / v : 0.0;
}

void fitProbeValues(const std::vector<ShRgb>& own, const std::vector<double>& own_confidence,
                    const std::vector<FitObservation>& observations, std::vector<ShRgb>* out,
                    FitStats* stats) {
  const size_t n = own.size();
  *stats = FitStats{};
  stats->probes = n;
  *out = own;
  std::vector<uint8_t> read(n, 0);
  for (const FitObservation& o : observations) {
    if (!(o.confidence > 0) || o.count == 0) continue;
    ++stats->observations;
    for (uint32_t a = 0; a < o.count; ++a) read[o.probes[a]] = 1;
  }
  if (stats->observations == 0 || own_confidence.size() != n) return;
  for (uint8_t r : read) stats->moved += r;
  // A probe without confidence in its own value (an exact zero error and brightness) would
  // leave a row with nothing on its diagonal where no observation reads it: give it a tiny one.
  std::vector<double> conf = own_confidence;
  for (double& c : conf)
    if (!(c > 0)) c = 1e-30;
  const SparseMatrix m = normalMatrix(conf, observations);
  std::vector<std::vector<double>> rhs(kShFloats, std::vector<double>(n));
  for (size_t i = 0; i < n; ++i)
    for (int k = 0; k < kShFloats; ++k) rhs[size_t(k)][i] = conf[i] * double(own[i][size_t(k)]);
  for (const FitObservation& o : observations) {
    if (!(o.confidence > 0)) continue;
    for (uint32_t a = 0; a < o.count; ++a)
      for (int k = 0; k < kShFloats; ++k)
        rhs[size_t(k)][o.probes[a]] += o.confidence * double(o.weights[a]) * double(o.sh[size_t(k)]);
  }
  std::vector<uint32_t> iterations(kShFloats, 0);
  std::vector<double> residual(kShFloats, 0.0);
  parallelFor(kShFloats, 1, [&](size_t begin, size_t end) {
    for (size_t k = begin; k != end; ++k) {
      std::vector<double> x(n);
      for (size_t i = 0; i < n; ++i) x[i] = double(own[i][k]);
      iterations[k] = conjugateGradients(m, rhs[k], &x, &residual[k]);
      for (size_t i = 0; i < n; ++i)
        if (read[i]) (*out)[i][k] = float(x[i]);
    }
  });
  for (int k = 0; k < kShFloats; ++k) {
    stats->iterations = std::max(stats->iterations, iterations[size_t(k)]);
    stats->residual = std::max(stats->residual, residual[size_t(k)]);
  }
  stats->misfit_before = misfit(own, observations);
  stats->misfit_after = misfit(*out, observations);
}

}  // namespace probebake
