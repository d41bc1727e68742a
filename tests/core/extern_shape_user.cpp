// A user of an explicitly instantiated learner shape (extern template in
// pgpe_learner.hpp): core:extern_shape_not_recompiled checks with nm that
// this object calls, and defines none of, the learner's big members: they come from
// the iwpgpe::core archive, which is what keeps the build's CPU down.
// Compiled again with IWPGPE_SHAPE_P=7 (no explicit instantiation) as the
// check's canary, which compiles them itself and must fail the check.
#include "iwpgpe/pgpe_learner.hpp"

#ifndef IWPGPE_SHAPE_P
#define IWPGPE_SHAPE_P 55
#endif

using ShapeUser = iwpgpe::PgpeLearner<double, IWPGPE_SHAPE_P, 64>;
iwpgpe::Status use_extern_shape(ShapeUser& l, ShapeUser::Vector& theta);
iwpgpe::Status use_extern_shape(ShapeUser& l, ShapeUser::Vector& theta) {
  (void)l.configure(ShapeUser::default_config(), ShapeUser::Vector::Zero(), 1U);
  (void)l.draw(theta);
  (void)l.record_return(1.0);
  return l.update();
}
