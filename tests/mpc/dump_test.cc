// Runs `slb mpc dump` and reads the JSON back: the dumped dual-arm QP in standard form must be
// the stacked per-arm QPs, and the dumped (x, y) must satisfy its KKT conditions.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <Eigen/Eigenvalues>

#include <cstdlib>
#include <filesystem>
#include <fstream>

namespace {

Eigen::VectorXd Vec(const nlohmann::json& j) {
  const std::vector<double> v = j.get<std::vector<double>>();
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

Eigen::MatrixXd FromTriplets(const nlohmann::json& t, int rows, int cols, bool symmetric_upper) {
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(rows, cols);
  const auto i = t["i"].get<std::vector<int>>();
  const auto j = t["j"].get<std::vector<int>>();
  const auto v = t["v"].get<std::vector<double>>();
  EXPECT_EQ(i.size(), v.size());
  for (size_t k = 0; k < v.size(); ++k) {
    if (symmetric_upper) {
      EXPECT_LE(i[k], j[k]);
    }
    m(i[k], j[k]) += v[k];
    if (symmetric_upper && i[k] != j[k]) m(j[k], i[k]) += v[k];
  }
  return m;
}

TEST(MpcDump, DumpedQpsSatisfyTheirKktConditions) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "slb_mpc_dump_test";
  std::filesystem::remove_all(dir);
  ASSERT_TRUE(std::filesystem::exists(SLB_CLI_PATH)) << "build the `slb` target first: " << SLB_CLI_PATH;
  const std::string cmd = std::string(SLB_CLI_PATH) + " mpc dump --steps 6 --horizon 12 --out " + dir.string() +
                          " > /dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  for (int k = 0; k < 6; ++k) {
    char name[32];
    std::snprintf(name, sizeof(name), "dump_%04d.json", k);
    std::ifstream f(dir / name);
    ASSERT_TRUE(f.good()) << name;
    const nlohmann::json j = nlohmann::json::parse(f);
    const int n = j["n"], m = j["m"];
    EXPECT_EQ(n, 2 * 4 * 12);  // two arms x 4 joints x N
    EXPECT_EQ(m, 2 * 12 * 12);
    const Eigen::MatrixXd p = FromTriplets(j["P"], n, n, true);
    const Eigen::MatrixXd a = FromTriplets(j["A"], m, n, false);
    const Eigen::VectorXd q = Vec(j["q"]), l = Vec(j["l"]), u = Vec(j["u"]), x = Vec(j["x"]), y = Vec(j["y"]);
    ASSERT_EQ(q.size(), n);
    ASSERT_EQ(y.size(), m);
    EXPECT_EQ(j["status"], "solved");
    EXPECT_GT(j["solve_us"].get<double>(), 0.0);
    // Arms are decoupled: no P or A entry couples the first arm's variables with the second's.
    EXPECT_EQ(p.block(0, n / 2, n / 2, n / 2).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_EQ(a.block(0, n / 2, m / 2, n / 2).cwiseAbs().maxCoeff(), 0.0);
    // KKT: stationarity, primal feasibility, sign and complementarity of y.
    const Eigen::VectorXd ax = a * x;
    const double dual = (p * x + q + a.transpose() * y).lpNorm<Eigen::Infinity>();
    const double dual_scale = std::max((p * x).lpNorm<Eigen::Infinity>(), q.lpNorm<Eigen::Infinity>());
    EXPECT_LT(dual, 1e-9 + 1e-8 * dual_scale) << name;
    EXPECT_LT((ax - u).maxCoeff(), 1e-9) << name;
    EXPECT_LT((l - ax).maxCoeff(), 1e-9) << name;
    for (int r = 0; r < m; ++r) {
      if (y(r) > 0) {
        EXPECT_LT(u(r) - ax(r), 1e-9) << name << " row " << r;
      }
      if (y(r) < 0) {
        EXPECT_LT(ax(r) - l(r), 1e-9) << name << " row " << r;
      }
    }
    // P is positive definite (strictly convex QP).
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(p).eigenvalues().minCoeff(), 0.0);
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
