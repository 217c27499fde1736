// SPDX-License-Identifier: AGPL-3.0-or-later
// Each probe's SH order, chosen by its measured representation error: the probe's irradiance
// through bands 0-2 (then + 4, + 6) against its own exact, not band-limited, estimate at the
// evaluation normals (BakeSettings::irradiance_normals). A band is kept only when it lowers
// the error by more than twice its own noise, so a noisy high band is never stored.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "bake/bake.h"
#include "core/enum_names.h"

namespace probebake {

enum class ShOrderMode { kL2, kBand4, kBand6, kAuto };
// (auto may also mark a probe 0 or 1: bands 0, or 0-1, are enough; see probebake/sh_high.h.)
inline constexpr EnumName<ShOrderMode> kShOrderModes[] = {{ShOrderMode::kL2, "2"},
                                                          {ShOrderMode::kBand4, "4"},
                                                          {ShOrderMode::kBand6, "6"},
                                                          {ShOrderMode::kAuto, "auto"}};

struct ShOrderErrors {
  double l0 = 0, l1 = 0;  // max |E_L2 - E| / peak with bands 0, and 0-1, alone: what they drop
  double l2 = 0, band4 = 0, band6 = 0;          // max |E - E_exact| / peak over normals, RGB
  double noise4 = 0, noise6 = 0;                // the band's irradiance standard error / peak
};

// The largest of a set of irradiances over normals and channels (ProbeBake::irradiance).
double peakIrradiance(const std::vector<glm::vec3>& irradiance);

// The errors of one probe baked with irradiance normals and high bands.
// With `with_lobes`, each order's reading includes the probe's exact punctual lobes (what its
// bands miss of them), as a reader of a file that stores them (chunk PNC0) sees it.
ShOrderErrors shOrderErrors(const ProbeBake& b, const std::vector<glm::vec3>& normals,
                            bool with_lobes = false);

// auto: the lowest order within `target` (of the probe's peak: 0, 1, 2, 4 or 6), else the best
// one whose bands pay for their noise; a fixed mode returns its order.
uint8_t chooseShOrder(const ProbeBake& b, const std::vector<glm::vec3>& normals, ShOrderMode mode,
                      double target, bool with_lobes = false);

// Every probe's order and its truncated bands 4 and 6; both left empty when all are L2 (the
// file then has no chunk SHX0).
void shOrdersOf(const std::vector<ProbeBake>& baked, const std::vector<glm::vec3>& normals,
                ShOrderMode mode, double target, bool with_lobes, std::vector<uint8_t>* orders,
                std::vector<ShHighRgb>* high);

// The probes' exact punctual lobes into file->lobe_begin and file->lobes (both left empty when
// no probe sees a punctual light), and the lights they come from into
// file->punctual_sources and file->lobe_source (chunk PNL0), so a reader evaluates those at the
// point. `lights` are the scene's, which ProbeBake::lobe_lights index.
void punctualLobesOf(const std::vector<PunctualLight>& lights, const std::vector<ProbeBake>& baked,
                     ProbeFile* file);

// The two above a slice at a time (a merge that streams its shards): start, append each
// slice's probes in order, end (which empties what the whole-set functions leave empty).
void appendShOrders(const std::vector<ProbeBake>& baked, const std::vector<glm::vec3>& normals,
                    ShOrderMode mode, double target, bool with_lobes, std::vector<uint8_t>* orders,
                    std::vector<ShHighRgb>* high);
void endShOrders(std::vector<uint8_t>* orders, std::vector<ShHighRgb>* high);
void startPunctualLobes(const std::vector<PunctualLight>& lights, ProbeFile* file);
void appendPunctualLobes(const std::vector<ProbeBake>& baked, ProbeFile* file);
void endPunctualLobes(ProbeFile* file);

// Zeroes the bands above `order` in b.high.
void truncateHighBands(uint8_t order, ShHighRgb* high);

}  // namespace probebake
