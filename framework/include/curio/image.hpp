// SPDX-License-Identifier: MIT
// curio/image.hpp: what the agent is given of an image. No ground truth is reachable from
// here: the visual system learns from pixels inside boxes.
#pragma once

#include <string>
#include <vector>

#include <curio/box.hpp>

namespace curio {

/// One image of a dataset as the agent sees it.
struct ImageRef {
  std::string dataset_id;  ///< stable identity of the dataset (for feature caches)
  std::string image_path;  ///< absolute path of the image file
  int index = 0;           ///< position of the image in its dataset
  int width = 0;           ///< pixels
  int height = 0;
  std::vector<Box> boxes;  ///< the object proposals (ground-truth boxes, as in the paper)
};

/// A dataset as the agent sees it: its images, in order.
struct DatasetRef {
  std::string id;  ///< e.g. "standard-test@<content hash>"
  std::string directory;
  std::vector<ImageRef> images;
};

}  // namespace curio
