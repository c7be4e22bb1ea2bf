#include "auvlab/common/file_io.h"
#include "auvlab_revision.h"  // generated at build time (cmake/AuvlabRevision.cmake)

namespace auvlab {

std::string gitRevision() {
  return AUVLAB_GIT_REVISION;
}

}  // namespace auvlab
