// pin_harness.cpp -- Pinocchio called from C++: RNEA, CRBA and ABA per state (spraybench bench).
//
//   pin_harness MODEL_FILE [states]
//
// The model is built in code (addJoint + appendBodyToJoint; the wheel ships no urdfdom
// headers) from MODEL_FILE, which studies/bench/pinocchio_cpp.py writes from a Python
// Pinocchio model of the robot's URDF:
//   gravity gx gy gz
//   joint TYPE PARENT R11 R12 R13 R21 R22 R23 R31 R32 R33 px py pz MASS cx cy cz
//         Ixx Ixy Iyy Ixz Iyz Izz
// TYPE is RX, RY or RZ. The random states use the same generator as sb_bench.c. Prints one
// JSON object: the median over rounds of the time per state [us], and the results at the first
// state (to check the model against the Python one). States: at least 100.
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>
#include <algorithm>

#include <pinocchio/multibody.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/aba.hpp>

namespace pin = pinocchio;

static double now_us() {
    timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return 1e6 * double(ts.tv_sec) + 1e-3 * double(ts.tv_nsec);
}

static double uniform(unsigned long *s, double lo, double hi) {
    *s = *s * 6364136223846793005UL + 1442695040888963407UL;
    return lo + (hi - lo) * double(*s >> 11) / 9007199254740992.0;
}

static bool read_model(const char *path, pin::Model &model) {
    std::ifstream in(path);
    std::string line;
    while (std::getline(in, line)) {
        std::istringstream ss(line);
        std::string kind;
        ss >> kind;
        if (kind == "gravity") {
            double g[3];
            ss >> g[0] >> g[1] >> g[2];
            model.gravity.linear() << g[0], g[1], g[2];
        } else if (kind == "joint") {
            std::string type;
            int parent;
            double R[9], p[3], mass, c[3], I[6];
            ss >> type >> parent;
            for (double &v : R) ss >> v;
            for (double &v : p) ss >> v;
            ss >> mass >> c[0] >> c[1] >> c[2];
            for (double &v : I) ss >> v;
            if (!ss) return false;
            Eigen::Matrix3d rot;
            rot << R[0], R[1], R[2], R[3], R[4], R[5], R[6], R[7], R[8];
            pin::SE3 placement(rot, Eigen::Vector3d(p[0], p[1], p[2]));
            pin::JointIndex jid;
            std::string name = "joint" + std::to_string(model.njoints);
            if (type == "RX") jid = model.addJoint(parent, pin::JointModelRX(), placement, name);
            else if (type == "RY") jid = model.addJoint(parent, pin::JointModelRY(), placement, name);
            else if (type == "RZ") jid = model.addJoint(parent, pin::JointModelRZ(), placement, name);
            else return false;
            Eigen::Matrix3d inertia;
            inertia << I[0], I[1], I[3], I[1], I[2], I[4], I[3], I[4], I[5];
            model.appendBodyToJoint(jid, pin::Inertia(mass, Eigen::Vector3d(c[0], c[1], c[2]),
                                                      inertia), pin::SE3::Identity());
        }
    }
    return model.nv > 0;
}

static void print_vec(const char *name, const Eigen::VectorXd &v, bool last) {
    std::printf("\"%s\": [", name);
    for (Eigen::Index i = 0; i < v.size(); ++i) std::printf(i ? ", %.17g" : "%.17g", v[i]);
    std::printf(last ? "]" : "], ");
}

int main(int argc, char **argv) {
    if (argc < 2) {
        std::fprintf(stderr, "usage: pin_harness MODEL_FILE [states]\n");
        return 2;
    }
    pin::Model model;
    if (!read_model(argv[1], model)) {
        std::fprintf(stderr, "pin_harness: cannot read the model %s\n", argv[1]);
        return 2;
    }
    pin::Data data(model);
    const long n = argc > 2 ? std::max(100L, std::strtol(argv[2], nullptr, 10)) : 20000L;
    const int nv = model.nv, rounds = 7;
    const double PI = 3.14159265358979323846;
    std::vector<Eigen::VectorXd> q(n), qd(n), x3(n);
    unsigned long seed = 12345UL;
    for (long i = 0; i < n; ++i) {
        q[i].resize(nv), qd[i].resize(nv), x3[i].resize(nv);
        for (int j = 0; j < nv; ++j) q[i][j] = uniform(&seed, -PI, PI);
        for (int j = 0; j < nv; ++j) qd[i][j] = uniform(&seed, -2, 2);
        for (int j = 0; j < nv; ++j) x3[i][j] = uniform(&seed, -5, 5);
    }
    // timed in chunks of CHUNK states: a chunk that the scheduler preempts is an outlier, and
    // the median over all chunks of all rounds rejects it (as sb_bench.c does)
    const long CHUNK = 100;
    double sink = 0.0;
    std::vector<double> t[3];
    for (int r = 0; r < rounds; ++r) {
        for (int a = 0; a < 3; ++a) {
            for (long c0 = 0; c0 + CHUNK <= n; c0 += CHUNK) {
                double t0 = now_us();
                for (long i = c0; i < c0 + CHUNK; ++i) {
                    if (a == 0) sink += pin::rnea(model, data, q[i], qd[i], x3[i])[0];
                    else if (a == 1) sink += pin::crba(model, data, q[i])(0, 0);
                    else sink += pin::aba(model, data, q[i], qd[i], x3[i])[0];
                }
                t[a].push_back((now_us() - t0) / double(CHUNK));
            }
        }
    }
    for (auto &v : t) std::sort(v.begin(), v.end());
    Eigen::VectorXd tau = pin::rnea(model, data, q[0], qd[0], x3[0]);
    Eigen::MatrixXd M = pin::crba(model, data, q[0]);
    M.triangularView<Eigen::StrictlyLower>() = M.transpose().triangularView<Eigen::StrictlyLower>();
    Eigen::VectorXd Mv = Eigen::Map<Eigen::VectorXd>(M.data(), M.size());
    Eigen::VectorXd qdd = pin::aba(model, data, q[0], qd[0], x3[0]);
    std::printf("{\"states\": %ld, \"rounds\": %d, \"rnea_us\": %.4f, \"mass_matrix_us\": %.4f, "
                "\"forward_dynamics_us\": %.4f, \"pinocchio\": \"%s\", \"sink\": %.3g, ",
                n, rounds, t[0][t[0].size() / 2], t[1][t[1].size() / 2], t[2][t[2].size() / 2],
                PINOCCHIO_VERSION, sink);
    print_vec("q0", q[0], false);
    print_vec("qd0", qd[0], false);
    print_vec("x0", x3[0], false);
    print_vec("rnea0", tau, false);
    print_vec("mass_matrix0", Mv, false);
    print_vec("forward_dynamics0", qdd, true);
    std::printf("}\n");
    return 0;
}
