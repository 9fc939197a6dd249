#include "varen/model/version.h"

namespace varen {

const char* version() { return VAREN_VERSION; }

}  // namespace varen
