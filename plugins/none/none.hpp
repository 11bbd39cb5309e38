// plugins/none/none.hpp - the rejector that rejects nothing.
//
// The baseline of every comparison (and the right choice for already gated, static-only data):
// every detection is an inlier and the velocity is ordinary least squares on all of them, the
// normal equations of Kellner et al., "Instantaneous ego-motion estimation using Doppler radar",
// ITSC 2013 (or of a linear model's rows, ABI 1.1). stats.score: the sum of squared residuals sum_i
// e_i^2 [m^2/s^2]; termination ALL_INLIERS; iterations 0.
#pragma once

#include "rave/sdk/plugin.hpp"

namespace rave::plugins::none {

class NoRejection final : public sdk::OutlierRejector {
 public:
  static constexpr rave_capabilities capabilities = RAVE_CAPABILITY_LINEAR_MODEL;

  explicit NoRejection(sdk::ConfigReader&) {}
  NoRejection() = default;

  void reject(const sdk::RejectorCall& call, sdk::RejectorResult& result) override;
};

}  // namespace rave::plugins::none
