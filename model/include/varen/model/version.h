#pragma once

namespace varen {

// The toolkit's version, "MAJOR.MINOR.PATCH".
const char* version();

}  // namespace varen
