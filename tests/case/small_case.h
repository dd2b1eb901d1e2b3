// A small valid case for the case library's tests, to break one field at a
// time or to sweep: 0.6 m wide, one column of three 0.12 m tubes (the quick
// case's geometry), K = 300.
#pragma once

#include "hxdem/v1/case.pb.h"

namespace hxdem::casefile {

inline hxdem::v1::Case SmallCase() {
  hxdem::v1::Case c;
  c.mutable_particles()->set_diameter(0.04);
  auto* ex = c.mutable_exchanger();
  ex->set_width(0.6);
  ex->set_height(0.81);
  ex->set_depth(0.12);
  ex->set_fill_height(1.3);
  auto* g = c.mutable_tube_grid();
  g->add_column_x(0.3);
  for (double z : {0.135, 0.405, 0.675}) g->add_row_z(z);
  g->set_diameter(0.12);
  c.set_time_scale(300);
  return c;
}

}  // namespace hxdem::casefile
