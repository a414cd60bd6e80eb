// The protection table and the variant name derived from the protections.

#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "raster/raster.h"

namespace stencilref::raster {
namespace {

TEST(Protections, NaiveTurnsOffExactlyTheMirrorShadowAndReceiverStencils) {
    const Protections naive = Protections::naive();
    EXPECT_FALSE(naive.mirrorStencil);
    EXPECT_FALSE(naive.shadowStencil);
    EXPECT_FALSE(naive.receiverStencil);
    EXPECT_TRUE(naive.clipPlane);
    EXPECT_TRUE(naive.cullFlip);
    EXPECT_TRUE(naive.depthReset);
    EXPECT_TRUE(naive.casterClip);
    EXPECT_EQ(naive.disabledNames(),
              (std::vector<std::string>{"no-mirror-stencil", "no-shadow-stencil",
                                        "no-receiver-stencil"}));
}

TEST(Protections, TheTableHasOneRowPerSwitchEachOnByDefault) {
    const auto table = protectionTable();
    ASSERT_EQ(table.size(), 7u);
    for (const ProtectionInfo& info : table) {
        Protections p;
        EXPECT_TRUE(p.*info.flag) << info.toggle;
        p.*info.flag = false;
        EXPECT_EQ(p.disabledNames(), std::vector<std::string>{info.toggle});
    }
}

TEST(VariantName, IsStencilWhenNoProtectionIsOff) {
    EXPECT_EQ(variantName(Protections{}), "stencil");
}

TEST(VariantName, IsNaiveWhenExactlyTheThreeStencilProtectionsAreOff) {
    Protections p;
    p.mirrorStencil = false;
    p.shadowStencil = false;
    p.receiverStencil = false;
    EXPECT_EQ(variantName(p), "naive");
}

TEST(VariantName, ListsTheProtectionsOffOtherwiseInTableOrder) {
    Protections one;
    one.clipPlane = false;
    EXPECT_EQ(variantName(one), "no-clip-plane");

    Protections twoOfTheStencils;
    twoOfTheStencils.receiverStencil = false;
    twoOfTheStencils.mirrorStencil = false;
    EXPECT_EQ(variantName(twoOfTheStencils), "no-mirror-stencil,no-receiver-stencil");

    Protections naivePlusOne = Protections::naive();
    naivePlusOne.casterClip = false;
    EXPECT_EQ(variantName(naivePlusOne),
              "no-mirror-stencil,no-shadow-stencil,no-receiver-stencil,no-caster-clip");

    Protections none;
    for (const ProtectionInfo& info : protectionTable()) none.*info.flag = false;
    EXPECT_EQ(variantName(none),
              "no-mirror-stencil,no-clip-plane,no-cull-flip,no-depth-reset,no-shadow-stencil,"
              "no-receiver-stencil,no-caster-clip");
}

TEST(Protections, NamesReadBackToTheProtectionsThatMadeThem) {
    EXPECT_EQ(protectionsFromName("stencil"), Protections{});
    EXPECT_EQ(protectionsFromName("naive"), Protections::naive());
    Protections two;
    two.clipPlane = false;
    two.casterClip = false;
    EXPECT_EQ(protectionsFromName("no-clip-plane,no-caster-clip"), two);
    for (const ProtectionInfo& info : protectionTable()) {
        Protections one;
        one.*info.flag = false;
        EXPECT_EQ(protectionsFromName(info.toggle), one) << info.toggle;
        EXPECT_EQ(protectionsFromName(variantName(one)), one) << info.toggle;
    }
}

TEST(Protections, UnknownRepeatedOrEmptyNamesAreRefused) {
    for (const char* bad : {"", "stencil,", "no-clip", "no-clip-plane,", ",no-clip-plane",
                            "no-clip-plane,no-clip-plane", "--no-clip-plane", "Naive"})
        EXPECT_EQ(protectionsFromName(bad), std::nullopt) << bad;
}

}  // namespace
}  // namespace stencilref::raster
