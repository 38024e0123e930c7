// The gap list's summary line: count with the right singular/plural and the total area.
#include "ui/widgets/GapListWidget.h"

#include <QLabel>

#include <gtest/gtest.h>

#include <vector>

namespace qs {
namespace {

Gap gap(int id, double areaMm2) {
    Gap g;
    g.id = id;
    g.knots = 4;
    g.areaMm2 = areaMm2;
    return g;
}

TEST(GapListWidget, SummarySaysGapOrGapsAndTheTotalArea) {
    ui::GapListWidget list;
    auto* summary = list.findChild<QLabel*>(QStringLiteral("gapSummary"));
    ASSERT_NE(summary, nullptr);
    EXPECT_EQ(summary->text(), QStringLiteral("0 gaps, 0.0 mm² in total"));
    list.setMeshGaps(0, 0, 0, {gap(0, 2.5)});
    EXPECT_EQ(list.gapCount(), 1);
    EXPECT_EQ(summary->text(), QStringLiteral("1 gap, 2.5 mm² in total"));
    list.setMeshGaps(1, 1, 0, {gap(0, 1.5), gap(1, 0.5)});
    EXPECT_EQ(list.gapCount(), 3);
    EXPECT_EQ(summary->text(), QStringLiteral("3 gaps, 4.5 mm² in total"));
    list.setMeshGaps(1, 1, 0, {});
    EXPECT_EQ(summary->text(), QStringLiteral("1 gap, 2.5 mm² in total"));
    list.clear();
    EXPECT_EQ(summary->text(), QStringLiteral("0 gaps, 0.0 mm² in total"));
}

}  // namespace
}  // namespace qs

namespace qs {
namespace {

// The minimum area hides the small gaps from the list (also gaps that arrive later) and the
// summary still counts every gap.
TEST(GapListWidget, MinimumAreaHidesSmallGapsButKeepsThemCounted) {
    ui::GapListWidget list;
    auto* summary = list.findChild<QLabel*>(QStringLiteral("gapSummary"));
    ASSERT_NE(summary, nullptr);
    list.setMeshGaps(0, 0, 0, {gap(0, 2.5), gap(1, 0.2), gap(2, 0.19)});
    EXPECT_EQ(list.shownGapCount(), 3);
    list.setMinAreaMm2(0.5);
    EXPECT_DOUBLE_EQ(list.minAreaMm2(), 0.5);
    EXPECT_EQ(list.gapCount(), 3);
    EXPECT_EQ(list.shownGapCount(), 1);
    EXPECT_EQ(summary->text(), QStringLiteral("3 gaps, 2.9 mm² in total; 1 of at least 0.50 mm² shown"));
    list.setMeshGaps(1, 0, 1, {gap(0, 0.4), gap(1, 0.6)});
    EXPECT_EQ(list.gapCount(), 5);
    EXPECT_EQ(list.shownGapCount(), 2);
    list.setMinAreaMm2(-1.0);  // treated as 0: everything shown again
    EXPECT_EQ(list.shownGapCount(), 5);
    EXPECT_EQ(summary->text(), QStringLiteral("5 gaps, 3.9 mm² in total"));
}

}  // namespace
}  // namespace qs
