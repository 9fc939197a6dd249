#pragma once
// Crash-safe output: data goes to "<path>.tmp-<pid>" and is renamed over `path` only when it
// is complete, so an interrupted run never leaves a half-written file that a later run trusts.

#include <functional>
#include <iosfwd>
#include <string>

namespace varen {

// Writes `bytes` to `path` atomically. Throws varen::Error naming the path on any I/O failure;
// on failure nothing is left at `path` or at the temporary name.
void write_file_atomically(const std::string& path, const std::string& bytes);

// Calls `write(stream)` on a binary stream opened at a temporary name, then renames it over
// `path`. If `write` throws, the temporary file is removed and the exception propagates.
void write_stream_atomically(const std::string& path, const std::function<void(std::ostream&)>& write);

// Crash-safe output of a folder of files: `write(temporary)` fills a fresh sibling folder
// "<directory>.tmp-<pid>", which is then renamed to `directory`, so the folder appears complete
// or not at all. An existing `directory` is replaced only when it is empty or holds nothing but
// regular files whose names `replaceable` accepts (the files an earlier write of the same kind
// left); anything else in it, or a `directory` that is not a folder, throws varen::Error naming it
// before `write` is called. If `write` throws, the temporary folder is removed and the exception
// propagates; `directory` is left as it was.
void write_directory_atomically(const std::string& directory,
                                const std::function<void(const std::string& temporary)>& write,
                                const std::function<bool(const std::string& file_name)>& replaceable);

// Reads a whole file; throws varen::Error naming the path when it cannot be opened.
std::string read_file(const std::string& path);

}  // namespace varen
