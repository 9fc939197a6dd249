#pragma once
// Base64 (RFC 4648, standard alphabet, '=' padding) for embedding images in HTML data URIs.

#include <string>

namespace varen::tools {

std::string base64_encode(const std::string& bytes);

}  // namespace varen::tools
