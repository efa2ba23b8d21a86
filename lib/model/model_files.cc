#include "model/model_files.h"

namespace slb::model {

ModelFiles ModelFiles::Load(const std::filesystem::path& data_dir) {
  return ModelFiles{LoadAnthropometricTable(data_dir / kAnthropometricsFile),
                    LoadBackpack(data_dir / kBackpackFile), LoadMarkerSet(data_dir / kMarkerSetFile)};
}

}  // namespace slb::model
