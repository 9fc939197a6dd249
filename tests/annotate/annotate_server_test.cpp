// The annotation server over real HTTP on 127.0.0.1: the token, the scans it serves and refuses,
// and its JSON errors.

#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <thread>

#include "support/capsule_horse_model.h"
#include "varen/cleaning/point_cloud_io.h"
#include "varen/tools/annotate/annotate_server.h"
// After Eigen: httplib.h brings in <resolv.h>, whose `_res` macro breaks Eigen's parameter names.
#include <httplib.h>

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

class AnnotateServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    // One folder per test: ctest runs them as processes side by side.
    root_ = fs::temp_directory_path() /
            ("varen-annotate-server-" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(root_);
    fs::create_directories(root_);
    scan_ = (root_ / "scan.ply").string();
    varen::model::PointCloud cloud;
    cloud.points = Eigen::MatrixX3d::Random(50, 3);  // metres, within 1 m of the origin
    varen::cleaning::write_point_cloud_ply(scan_, cloud);
    session_ = std::make_unique<varen::tools::AnnotationSession>(
        model_, std::vector<varen::tools::AnnotationItem>{varen::tools::scan_item(scan_)});
    varen::tools::AnnotateServerOptions options;
    options.token = "0123456789abcdef";
    server_ = std::make_unique<varen::tools::AnnotateServer>(*session_, options);
    thread_ = std::thread([this] { server_->run(); });
    client_ = std::make_unique<httplib::Client>("127.0.0.1", server_->port());
  }
  void TearDown() override {
    server_->stop();
    thread_.join();
    fs::remove_all(root_);
  }

  std::string query(const std::string& path, const std::string& scan = "") const {
    httplib::Params params{{"token", "0123456789abcdef"}};
    if (!scan.empty()) params.emplace("scan", scan);
    return path + "?" + httplib::detail::params_to_query_str(params);
  }

  static std::string error_of(const httplib::Result& result) { return json::parse(result->body).at("error"); }

  fs::path root_;
  std::string scan_;
  varen::model::BodyModel model_ = varen::testing::make_capsule_horse_model(6);
  std::unique_ptr<varen::tools::AnnotationSession> session_;
  std::unique_ptr<varen::tools::AnnotateServer> server_;
  std::thread thread_;
  std::unique_ptr<httplib::Client> client_;
};

TEST_F(AnnotateServerTest, ServesThePageAndTheScanOnlyWithTheToken) {
  EXPECT_EQ(server_->url(), "http://127.0.0.1:" + std::to_string(server_->port()) + "/?token=0123456789abcdef");
  for (const char* path : {"/", "/api/session", "/annotate.js", "/api/scan?scan=x", "/?token=0123456789abcdee"}) {
    const httplib::Result refused = client_->Get(path);
    ASSERT_TRUE(refused);
    EXPECT_EQ(refused->status, 403) << path;
    EXPECT_NE(error_of(refused).find("token"), std::string::npos);
  }
  const httplib::Result page = client_->Get(query("/"));
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  EXPECT_NE(page->body.find("<canvas id=\"canvas\">"), std::string::npos);
  EXPECT_NE(client_->Get(query("/scene_viewer.js"))->body.find("class VarenSceneViewer"), std::string::npos);
  const httplib::Result scan = client_->Get(query("/api/scan", scan_));
  ASSERT_TRUE(scan);
  EXPECT_EQ(scan->status, 200);
  EXPECT_EQ(scan->body.size(), 50u * 12);
  EXPECT_EQ(json::parse(client_->Get(query("/api/session"))->body)["items"][0]["points"], 50);
}

TEST_F(AnnotateServerTest, RefusesPathsOutsideTheScansWithJsonErrors) {
  const httplib::Result outside = client_->Get(query("/api/scan", "/etc/passwd"));
  ASSERT_TRUE(outside);
  EXPECT_EQ(outside->status, 403);
  EXPECT_EQ(error_of(outside), "/etc/passwd: not one of the annotated scans");
  EXPECT_EQ(client_->Get(query("/api/mesh", scan_))->status, 404);  // no model.ply beside it
  const httplib::Result other = client_->Get(query("/../scan.ply"));
  ASSERT_TRUE(other);
  EXPECT_EQ(other->status, 404);
  EXPECT_NE(error_of(other).find("not served"), std::string::npos);
  EXPECT_EQ(client_->Get(query("/api/scan"))->status, 400);
}

TEST_F(AnnotateServerTest, SavesValidLandmarksAndRefusesTheRest) {
  const std::string name = model_.landmarks.begin()->first;
  const httplib::Result unknown =
      client_->Post(query("/api/landmarks", scan_), R"({"units": "m", "landmarks": {"hoof_of_doom": [0, 0, 0]}})",
                    "application/json");
  ASSERT_TRUE(unknown);
  EXPECT_EQ(unknown->status, 400);
  EXPECT_NE(error_of(unknown).find("hoof_of_doom"), std::string::npos);
  EXPECT_EQ(client_->Post(query("/api/landmarks", scan_), "{\"units\": ", "application/json")->status, 400);
  EXPECT_FALSE(fs::exists(root_ / "scan.landmarks.json"));
  const httplib::Result saved =
      client_->Post(query("/api/landmarks", scan_),
                    json{{"units", "m"}, {"landmarks", {{name, {0.1, 0.2, 0.3}}}}}.dump(), "application/json");
  ASSERT_TRUE(saved);
  EXPECT_EQ(saved->status, 200);
  EXPECT_EQ(json::parse(saved->body)["written"], (root_ / "scan.landmarks.json").string());
}

}  // namespace
