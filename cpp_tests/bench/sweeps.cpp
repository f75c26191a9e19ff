#include "cases.hpp"

namespace bench {

void sweep_cases(Results& res, const Config&) {
  Row r;
  r.group = "sweep";
  r.scene = "–";
  r.op = "cull, drop_transparent, consolidate, compress";
  r.run = false;
  r.note = "not run: the reduction functions are not in this build";
  res.rows.push_back(r);
}

}  // namespace bench
