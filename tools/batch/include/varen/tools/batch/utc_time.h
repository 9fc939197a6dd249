#pragma once
// The time stamps of run summaries and lock files.

#include <string>

namespace varen::tools {

// The current time in UTC, ISO 8601 to the second: "2026-01-31T12:00:00Z" (sorts as text).
std::string utc_now();

}  // namespace varen::tools
