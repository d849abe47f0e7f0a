#include "gateway/plan_scene.h"

#include "common/config/cell_file.h"

namespace cellplan::gateway {

PlanScene::PlanScene(Backends& backends, const cellplan::v1::PlanRequest& request, bool enabled)
    : backends_(backends), request_(request) {
  if (!enabled) return;
  hash_ = config::CellContentHash(request.robot(), request.cell());
  registered_ = backends_.RegisterScene(hash_, request.robot(), request.cell());
}

PlanScene::~PlanScene() {
  if (registered_) backends_.UnregisterScene(hash_);
}

}  // namespace cellplan::gateway
