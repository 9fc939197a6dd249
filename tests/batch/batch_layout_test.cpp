// The dataset layout reader and the shard split of `varen register`.

#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "batch/batch_fixture.h"
#include "varen/model/error.h"
#include "varen/tools/batch/dataset_layout.h"
#include "varen/tools/batch/dataset_shard.h"

namespace varen::tools {
namespace {

using testing::BatchScratch;
namespace batch_fs = std::filesystem;

void touch(const std::string& path) {
  batch_fs::create_directories(batch_fs::path(path).parent_path());
  std::ofstream(path) << "x";
}

bool has_note_about(const DatasetLayout& layout, const std::string& fragment) {
  return std::any_of(layout.notes.begin(), layout.notes.end(),
                     [&](const std::string& note) { return note.find(fragment) != std::string::npos; });
}

TEST(BatchLayout, FindsHorsesSequencesFramesInNameOrderAndNotesTheRest) {
  BatchScratch dir("layout");
  const std::string root = dir.file("data");
  touch(root + "/b_horse/prototype/scan.ply");
  touch(root + "/b_horse/prototype/scan.landmarks.json");
  touch(root + "/b_horse/prototype/notes.txt");
  touch(root + "/b_horse/sequences/walk/frame_000002.ply");
  touch(root + "/b_horse/sequences/walk/frame_000000.PLY");
  touch(root + "/b_horse/sequences/walk/frame_000001.pcd");
  touch(root + "/b_horse/sequences/walk/landmarks.json");
  touch(root + "/b_horse/sequences/walk/thumbs.db");
  touch(root + "/a_horse/prototype/p.ply");
  touch(root + "/a_horse/sequences/trot/f0.ply");
  touch(root + "/ground-truth/dataset.json");
  touch(root + "/README.txt");

  const DatasetLayout layout = read_dataset_layout(root);
  ASSERT_EQ(layout.horses.size(), 2u);
  EXPECT_EQ(layout.horses[0].name, "a_horse");
  EXPECT_TRUE(layout.horses[0].prototype_landmarks.empty());
  const DatasetHorse& b = layout.horses[1];
  EXPECT_EQ(batch_fs::path(b.prototype_scan).filename(), "scan.ply");
  EXPECT_EQ(batch_fs::path(b.prototype_landmarks).filename(), "scan.landmarks.json");
  ASSERT_EQ(b.sequences.size(), 1u);
  const DatasetSequence& walk = b.sequences[0];
  EXPECT_EQ(walk.key(), "b_horse/walk");
  ASSERT_EQ(walk.frames.size(), 3u);
  EXPECT_EQ(walk.frames[0].name, "frame_000000");
  EXPECT_EQ(walk.frames[1].name, "frame_000001");
  EXPECT_EQ(walk.frames[2].name, "frame_000002");
  EXPECT_FALSE(walk.landmarks_path.empty());
  EXPECT_EQ(layout.frame_count(), 4);
  EXPECT_TRUE(has_note_about(layout, "ground-truth: ignored"));
  EXPECT_TRUE(has_note_about(layout, "README.txt: ignored"));
  EXPECT_TRUE(has_note_about(layout, "thumbs.db: ignored"));
  EXPECT_TRUE(has_note_about(layout, "notes.txt: ignored"));
  EXPECT_TRUE(has_note_about(layout, "p.ply: no p.landmarks.json"));
}

TEST(BatchLayout, AFolderWithoutHorsesIsOneClearError) {
  BatchScratch dir("layout-empty");
  touch(dir.file("data/stray.ply"));
  try {
    read_dataset_layout(dir.file("data"));
    FAIL() << "expected an error";
  } catch (const Error& error) {
    EXPECT_NE(std::string(error.what()).find("no horse folders"), std::string::npos) << error.what();
  }
  EXPECT_THROW(read_dataset_layout(dir.file("missing")), Error);
}

DatasetLayout many_sequences() {
  DatasetLayout layout;
  for (int h = 0; h < 3; ++h) {
    DatasetHorse horse;
    horse.name = "horse_" + std::to_string(h);
    for (int s = 0; s < 2 + h; ++s) {
      DatasetSequence sequence;
      sequence.horse = horse.name;
      sequence.name = "seq_" + std::to_string(s);
      sequence.frames.push_back({"f", "f.ply"});
      horse.sequences.push_back(sequence);
    }
    layout.horses.push_back(horse);
  }
  return layout;  // 2 + 3 + 4 = 9 sequences.
}

TEST(BatchShard, ShardsPartitionTheSequencesExactlyAndEvenly) {
  const DatasetLayout layout = many_sequences();
  for (int count = 1; count <= 10; ++count) {
    std::multiset<std::string> seen;
    size_t smallest = 100, largest = 0;
    for (int index = 0; index < count; ++index) {
      const std::vector<const DatasetSequence*> part = shard_sequences(layout, {index, count});
      for (const DatasetSequence* sequence : part) seen.insert(sequence->key());
      smallest = std::min(smallest, part.size());
      largest = std::max(largest, part.size());
      std::vector<std::string> again;
      for (const DatasetSequence* sequence : shard_sequences(layout, {index, count})) again.push_back(sequence->key());
      std::vector<std::string> first;
      for (const DatasetSequence* sequence : part) first.push_back(sequence->key());
      EXPECT_EQ(first, again);
    }
    EXPECT_EQ(seen.size(), 9u) << count;
    for (const std::string& key : seen) EXPECT_EQ(seen.count(key), 1u) << key << " in shards of " << count;
    EXPECT_LE(largest - smallest, 1u) << count;
  }
}

TEST(BatchShard, ParsesIOfNAndRejectsEverythingElse) {
  const Shard shard = parse_shard("3/8");
  EXPECT_EQ(shard.index, 3);
  EXPECT_EQ(shard.count, 8);
  for (const char* bad : {"8/8", "-1/4", "1/0", "1", "a/b", "1/2/3", "", "/4", "2/"})
    EXPECT_THROW(parse_shard(bad), Error) << bad;
}

}  // namespace
}  // namespace varen::tools
