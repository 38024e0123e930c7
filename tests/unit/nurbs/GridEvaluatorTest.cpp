// GridEvaluator keeps the v-contraction of each pole row in a ring while the u span advances
// (instead of contracting all p + 1 rows at every span change). A one-row evaluator contracts
// every row fresh, i.e. computes exactly what the previous per-span version did, so the batch must
// be bit-identical to one-row evaluators; and equal to NurbsSurface::evaluate within rounding.
#include "core/nurbs/GridEvaluator.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <vector>

namespace qs {
namespace {

/// Rational surface with non-uniform clamped knots over [0, 1]^2 (span widths vary 1:4).
NurbsSurface randomSurface(int p, int q, int nu, int nv, std::mt19937& rng) {
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    auto knots = [&](int degree, int poles) {
        std::vector<double> k(std::size_t(degree + 1), 0.0);
        std::vector<double> widths(std::size_t(poles - degree));
        for (double& w : widths) w = 1.0 + 3.0 * unit(rng);
        double sum = 0.0;
        for (double w : widths) sum += w;
        double at = 0.0;
        for (std::size_t i = 0; i + 1 < widths.size(); ++i) k.push_back(at += widths[i] / sum);
        k.insert(k.end(), std::size_t(degree + 1), 1.0);
        return KnotVector(degree, k);
    };
    std::vector<Eigen::Vector3d> poles;
    std::vector<double> weights;
    for (int i = 0; i < nu; ++i)
        for (int j = 0; j < nv; ++j) {
            poles.emplace_back(i + 0.3 * unit(rng), j + 0.3 * unit(rng), 2.0 * unit(rng));
            weights.push_back(0.5 + unit(rng));
        }
    return NurbsSurface(knots(p, nu), knots(q, nv), std::move(poles), std::move(weights));
}

struct Sample {
    bool valid;
    Eigen::Vector3d p, su, sv, suu, suv, svv;
};

void evaluateInto(const GridEvaluator& ev, std::vector<Sample>& out, int rowBegin = 0, int rowEnd = -1) {
    out.resize(std::size_t(ev.sizeU()) * std::size_t(ev.sizeV()));
    ev.forEach([&](int iu, int iv, const SurfaceDerivatives& d) {
        out[std::size_t(iu) * std::size_t(ev.sizeV()) + std::size_t(iv)] = {d.valid, d.p, d.su, d.sv, d.suu, d.suv, d.svv};
    }, rowBegin, rowEnd);
}

std::vector<Sample> evaluateAll(const GridEvaluator& ev) {
    std::vector<Sample> out;
    evaluateInto(ev, out);
    return out;
}

void expectBitIdentical(const Sample& a, const Sample& b) {
    EXPECT_EQ(a.valid, b.valid);
    EXPECT_EQ(a.p, b.p);
    EXPECT_EQ(a.su, b.su);
    EXPECT_EQ(a.sv, b.sv);
    EXPECT_EQ(a.suu, b.suu);
    EXPECT_EQ(a.suv, b.suv);
    EXPECT_EQ(a.svv, b.svv);
}

TEST(GridEvaluator, RingOfPoleRowsIsBitIdenticalToFreshContraction) {
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    int compared = 0;
    for (const auto& [p, q, nu, nv] : {std::array<int, 4>{3, 3, 40, 30}, std::array<int, 4>{2, 3, 25, 9},
                                       std::array<int, 4>{3, 1, 7, 12}, std::array<int, 4>{1, 2, 6, 5}}) {
        const NurbsSurface s = randomSurface(p, q, nu, nv, rng);
        // Dense rows (several per span), a few per span, sparse (spans skipped), unsorted, repeated,
        // both domain ends.
        for (const int rows : {300, 37, 5}) {
            std::vector<double> us, vs;
            for (int i = 0; i < rows; ++i) us.push_back(unit(rng));
            us.push_back(0.0);
            us.push_back(1.0);
            us.push_back(us[3]);
            for (int j = 0; j < 23; ++j) vs.push_back(unit(rng));
            vs.push_back(1.0);
            for (const int order : {0, 1, 2}) {
                SCOPED_TRACE(testing::Message() << "degree " << p << ", " << q << " rows " << rows << " order " << order);
                const GridEvaluator ev(s, us, vs, order);
                const std::vector<Sample> all = evaluateAll(ev);
                // Split like the worker threads, at arbitrary rows (mid-span).
                const int mid = ev.sizeU() / 3;
                std::vector<Sample> split;
                evaluateInto(ev, split, 0, mid);
                evaluateInto(ev, split, mid, ev.sizeU());
                for (std::size_t iu = 0; iu < us.size(); ++iu) {
                    const GridEvaluator one(s, {us[iu]}, vs, order);
                    const std::vector<Sample> fresh = evaluateAll(one);
                    for (std::size_t iv = 0; iv < vs.size(); ++iv) {
                        const std::size_t k = iu * vs.size() + iv;
                        expectBitIdentical(all[k], fresh[iv]);
                        expectBitIdentical(split[k], fresh[iv]);
                        SurfaceDerivatives d;
                        s.evaluate(us[iu], vs[iv], d, order);
                        ASSERT_TRUE(d.valid);
                        EXPECT_LE((all[k].p - d.p).norm(), 1e-12 * (1.0 + d.p.norm()));
                        if (order >= 1) {
                            EXPECT_LE((all[k].su - d.su).norm(), 1e-10 * (1.0 + d.su.norm()));
                        }
                        if (order >= 2) {
                            EXPECT_LE((all[k].svv - d.svv).norm(), 1e-9 * (1.0 + d.svv.norm()));
                        }
                        ++compared;
                    }
                }
            }
        }
    }
    EXPECT_GT(compared, 50000);
}

}  // namespace
}  // namespace qs
