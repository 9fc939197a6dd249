#include "command_lookup.h"

#include <algorithm>
#include <vector>

namespace varen::cli {
namespace {

std::vector<const CLI::App*> commands_of(const CLI::App& group) {
  return group.get_subcommands([](const CLI::App*) { return true; });
}

}  // namespace

CommandLookup look_up_command(const CLI::App& app, int argc, const char* const* argv) {
  CommandLookup lookup;
  lookup.group = &app;
  for (int i = 1; i < argc; ++i) {
    const std::string word = argv[i];
    if (word.empty() || word.front() == '-') return lookup;
    const std::vector<const CLI::App*> commands = commands_of(*lookup.group);
    if (commands.empty()) return lookup;  // a command: the rest are its arguments
    const auto next = std::find_if(commands.begin(), commands.end(),
                                   [&](const CLI::App* command) { return command->check_name(word); });
    if (next == commands.end()) {
      lookup.unknown = word;
      return lookup;
    }
    lookup.group = *next;
    lookup.path += (lookup.path.empty() ? "" : " ") + word;
  }
  lookup.missing = !commands_of(*lookup.group).empty();
  return lookup;
}

std::string unknown_command_message(const CommandLookup& lookup) {
  const std::string prefix = lookup.path.empty() ? "" : lookup.path + " ";
  std::string closest, known;
  std::size_t best = std::string::npos;
  for (const CLI::App* command : commands_of(*lookup.group)) {
    const std::size_t distance = edit_distance(lookup.unknown, command->get_name());
    if (distance < best) best = distance, closest = command->get_name();
    known += (known.empty() ? "" : ", ") + command->get_name();
  }
  // Close: a slip of one key, or of a third of a longer word; farther, a suggestion is a guess.
  const bool close = best <= std::max<std::size_t>(1, lookup.unknown.size() / 3);
  return "unknown command '" + prefix + lookup.unknown + "'" +
         (close ? " (did you mean '" + prefix + closest + "'?)" : " (commands: " + known + ")");
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

}  // namespace varen::cli
