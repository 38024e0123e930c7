// Device profiles: the shipped maps load with the documented values; broken files are refused
// with the file, the key and the reason.

#include "StageRig.h"

#include "core/common/Error.h"
#include "hardware/modbus/ModbusStage.h"
#include "hardware/modbus/StageProfile.h"

#include <gtest/gtest.h>

#include <fstream>

using namespace qs;
using namespace qs::hw;

namespace {

std::string writeTemp(const std::string& name, const std::string& text) {
    const std::string path = testing::TempDir() + "/qs_stage_" + name;
    std::ofstream(path) << text;
    return path;
}

/// Loads generic.json, applies `edit` to its JSON and returns the FormatError message.
std::string errorAfterEdit(const std::string& name, const std::function<void(Json&)>& edit) {
    Json j = Json::parseFile(test::profilePath("generic"));
    edit(j);
    const std::string path = writeTemp(name, j.dump(2));
    try {
        loadStageProfile(path);
    } catch (const FormatError& e) {
        EXPECT_EQ(e.file(), path);
        return e.what();
    }
    ADD_FAILURE() << "profile " << name << " was accepted";
    return "";
}

Json& member(Json& j, const std::string& key) {
    for (auto& kv : j.asObject())
        if (kv.first == key) return kv.second;
    throw std::runtime_error("no key " + key);
}

}  // namespace

TEST(StageProfile, AzProfileMatchesTheDocumentedMap) {
    const StageProfile p = loadStageProfile(test::profilePath("az"));
    EXPECT_EQ(p.wordOrder, WordOrder::HighFirst);
    EXPECT_EQ(p.moveBlockAddress, 0x0058);
    EXPECT_EQ(p.moveBlockLength, 16);
    EXPECT_EQ(p.field("type")->offset, 2);
    EXPECT_EQ(p.field("position")->offset, 4);
    EXPECT_EQ(p.field("trigger")->offset, 14);
    EXPECT_EQ(*p.field("trigger")->value, 1);
    EXPECT_EQ(*p.field("current")->value, 1000);  // 100.0 % in 0.1 % units
    EXPECT_EQ(p.moveTypes.at("absolute"), 1);
    EXPECT_EQ(p.moveTypes.at("incremental"), 2);
    EXPECT_EQ(p.moveTypes.at("wrapShortest"), 9);
    EXPECT_EQ(p.command.address, 0x007C);
    EXPECT_EQ(p.command.words, 2);
    EXPECT_EQ(p.command.bit("start"), 3);
    EXPECT_EQ(p.command.bit("stop"), 5);
    EXPECT_EQ(p.position.address, 0x00CC);
    EXPECT_EQ(p.alarmCode.address, 0x0080);
    EXPECT_EQ(p.alarmText(0x30), "overload");
    EXPECT_EQ(p.outputs.at("laser").kind, ProfileOutput::Kind::CommandBit);
    EXPECT_EQ(defaultBinding(p, 2), (std::pair<int, int>{3, 0}));  // one slave per axis
}

TEST(StageProfile, GenericProfileUsesChannelsAndMoveIds) {
    const StageProfile p = loadStageProfile(test::profilePath("generic"));
    EXPECT_EQ(p.startField, "moveId");
    ASSERT_TRUE(p.lastMoveId);
    EXPECT_EQ(p.lastMoveId->addressFor(2), 0x0004 + 16);
    EXPECT_EQ(p.moveBlockAddress + p.moveBlockStride * 1, 0x0110);
    EXPECT_TRUE(p.commandSelfClearing);
    EXPECT_EQ(defaultBinding(p, 2), (std::pair<int, int>{1, 2}));
    // The jog block of channel 2 (0x0320, 11 registers) is the highest register block.
    EXPECT_EQ(p.registerSpan(3), 0x0320 + 11);
    ASSERT_TRUE(p.jog);
    EXPECT_EQ(p.jog->addressFor(1), 0x0310);
    EXPECT_DOUBLE_EQ(p.jog->keepAliveTimeoutS, 0.3);
    EXPECT_EQ(p.jog->field("velocity").words, 2);
    EXPECT_EQ(p.jog->field("jogId").offset, 10);
    EXPECT_FALSE(loadStageProfile(test::profilePath("az")).jog);  // the AZ map: fallback jog
}

TEST(StageProfile, InconsistentJogBlocksAreRefusedWithReason) {
    auto jog = [](Json& j) -> Json& { return member(j, "jogBlock"); };
    auto fields = [&](Json& j) -> Json& { return member(jog(j), "fields"); };
    std::string e = errorAfterEdit("jog_noid", [&](Json& j) {
        Json f = Json::object();
        for (auto& kv : fields(j).asObject())
            if (kv.first != "jogId") f.set(kv.first, kv.second);
        jog(j).set("fields", f);
    });
    EXPECT_NE(e.find("jogBlock.fields.jogId"), std::string::npos) << e;
    EXPECT_NE(e.find("missing required field"), std::string::npos) << e;
    e = errorAfterEdit("jog_overlap", [&](Json& j) { member(member(fields(j), "limitMax"), "offset") = Json(7.0); });
    EXPECT_NE(e.find("jogBlock.fields.limitMax.offset"), std::string::npos) << e;
    EXPECT_NE(e.find("overlaps"), std::string::npos) << e;
    e = errorAfterEdit("jog_keepalive", [&](Json& j) { member(jog(j), "keepAliveTimeoutMs") = Json(5.0); });
    EXPECT_NE(e.find("jogBlock.keepAliveTimeoutMs"), std::string::npos) << e;
    e = errorAfterEdit("jog_clash", [&](Json& j) { member(jog(j), "address") = Json(std::string("0x0200")); });
    EXPECT_NE(e.find("overlap"), std::string::npos) << e;
}

TEST(StageProfile, WordOrderRoundTrips) {
    std::uint16_t w[2];
    encodeWords(-2, 2, WordOrder::HighFirst, w);
    EXPECT_EQ(w[0], 0xFFFF);
    EXPECT_EQ(w[1], 0xFFFE);
    EXPECT_EQ(decodeWords(w, 2, WordOrder::HighFirst, true), -2);
    encodeWords(0x12345678, 2, WordOrder::LowFirst, w);
    EXPECT_EQ(w[0], 0x5678);
    EXPECT_EQ(decodeWords(w, 2, WordOrder::LowFirst, false), 0x12345678);
}

TEST(StageProfile, BrokenJsonNamesFileLineAndColumn) {
    const std::string path = writeTemp("broken.json", "{\n  \"name\": \"x\",\n  \"wordOrder\": highFirst\n}\n");
    try {
        loadStageProfile(path);
        FAIL();
    } catch (const FormatError& e) {
        EXPECT_EQ(e.file(), path);
        EXPECT_NE(e.location().find("line 3"), std::string::npos) << e.what();
    }
}

TEST(StageProfile, MissingKeyIsNamed) {
    const std::string msg = errorAfterEdit("missing.json", [](Json& j) {
        auto& o = member(j, "moveBlock").asObject();
        o.erase(std::remove_if(o.begin(), o.end(), [](const auto& kv) { return kv.first == "length"; }), o.end());
    });
    EXPECT_NE(msg.find("moveBlock.length"), std::string::npos) << msg;
    EXPECT_NE(msg.find("missing required key"), std::string::npos) << msg;
}

TEST(StageProfile, InconsistentMapsAreRefusedWithReason) {
    std::string msg = errorAfterEdit("overlap.json", [](Json& j) {
        member(member(member(j, "moveBlock"), "fields"), "speed").set("offset", 2);
    });
    EXPECT_NE(msg.find("moveBlock.fields.speed.offset"), std::string::npos) << msg;
    EXPECT_NE(msg.find("overlaps \"position\""), std::string::npos) << msg;

    msg = errorAfterEdit("bit.json", [](Json& j) { member(member(j, "command"), "bits").set("stop", 16); });
    EXPECT_NE(msg.find("command.bits.stop"), std::string::npos) << msg;
    EXPECT_NE(msg.find("outside [0, 15]"), std::string::npos) << msg;

    msg = errorAfterEdit("outside.json", [](Json& j) {
        member(member(member(j, "moveBlock"), "fields"), "moveId").set("offset", 10);
    });
    EXPECT_NE(msg.find("outside the block of length 10"), std::string::npos) << msg;

    msg = errorAfterEdit("noid.json", [](Json& j) {
        auto& o = member(j, "status").asObject();
        o.erase(std::remove_if(o.begin(), o.end(), [](const auto& kv) { return kv.first == "lastMoveId"; }), o.end());
    });
    EXPECT_NE(msg.find("status.lastMoveId"), std::string::npos) << msg;

    msg = errorAfterEdit("regs.json", [](Json& j) { member(member(j, "status"), "alarmCode").set("address", "0x0100"); });
    EXPECT_NE(msg.find("status.alarmCode.address"), std::string::npos) << msg;
    EXPECT_NE(msg.find("overlap moveBlock"), std::string::npos) << msg;

    msg = errorAfterEdit("order.json", [](Json& j) { j.set("wordOrder", "middleEndian"); });
    EXPECT_NE(msg.find("wordOrder"), std::string::npos) << msg;

    msg = errorAfterEdit("hex.json", [](Json& j) { member(j, "moveBlock").set("address", "0xZZ"); });
    EXPECT_NE(msg.find("moveBlock.address"), std::string::npos) << msg;

    msg = errorAfterEdit("types.json", [](Json& j) { member(j, "moveTypes").set("incremental", 1); });
    EXPECT_NE(msg.find("also used by \"absolute\""), std::string::npos) << msg;

    msg = errorAfterEdit("unknown.json", [](Json& j) { j.set("colour", "red"); });
    EXPECT_NE(msg.find("colour: unknown key"), std::string::npos) << msg;
}

TEST(StageConfig, LoadsTransportAxesAndBindings) {
    const std::string path = writeTemp("stage.json", R"({
      "transport": {"kind": "rtu", "device": "/dev/ttyUSB0", "baud": 57600, "parity": "N", "rs485": true,
                    "responseTimeoutS": 0.1},
      "profile": "az.json",
      "axes": [{"name": "X", "stepsPerUnit": 200, "softMin": 0, "softMax": 300, "slave": 3},
               {"name": "A", "kind": "rotary", "wrap": true, "stepsPerUnit": 100, "slave": 4}],
      "pollPeriodS": 0.002
    })");
    const ModbusStageConfig c = loadModbusStageConfig(path, std::string(QS_RESOURCES_DIR) + "/devices");
    EXPECT_EQ(c.transport.kind, ModbusTransport::Kind::Rtu);
    EXPECT_EQ(c.transport.device, "/dev/ttyUSB0");
    EXPECT_EQ(c.transport.baud, 57600);
    EXPECT_EQ(c.transport.parity, 'N');
    EXPECT_TRUE(c.transport.rs485);
    EXPECT_DOUBLE_EQ(c.transport.responseTimeoutS, 0.1);
    EXPECT_EQ(c.profile.moveBlockAddress, 0x0058);
    ASSERT_EQ(c.axes.size(), 2u);
    EXPECT_DOUBLE_EQ(c.axes[0].softMax, 300.0);
    EXPECT_TRUE(c.axes[1].wrap);
    EXPECT_EQ(c.bindings[0].slave, 3);
    EXPECT_EQ(c.bindings[1].slave, 4);
    EXPECT_DOUBLE_EQ(c.pollPeriodS, 0.002);

    const std::string bad = writeTemp("stage_bad.json", R"({"transport": {"kind": "can"}, "profile": "az.json", "axes": []})");
    try {
        loadModbusStageConfig(bad, std::string(QS_RESOURCES_DIR) + "/devices");
        FAIL();
    } catch (const FormatError& e) {
        EXPECT_EQ(e.file(), bad);
        EXPECT_NE(std::string(e.what()).find("transport.kind"), std::string::npos) << e.what();
    }
}

TEST(StageConfig, NumbersOutOfRangeOrNotIntegersNameKeyAndValue) {
    // These were truncated or cast silently: port 70000 connected to port 4464, slave 1.7 to 1,
    // a negative timeout became 1 ms, streamCapacity -5 a size near 2^64.
    const std::string axes = R"("axes": [{"name": "X", "stepsPerUnit": 100, "softMin": -10, "softMax": 10, "slave": 1}])";
    struct Case {
        std::string json;
        std::string expect;
    };
    const std::vector<Case> cases{
        {R"({"transport": {"port": 70000}, "profile": "generic.json", )" + axes + "}",
         "transport.port: must be an integer in [1, 65535], got 70000"},
        {R"({"transport": {"port": 502.5}, "profile": "generic.json", )" + axes + "}",
         "transport.port: must be an integer in [1, 65535], got 502.5"},
        {R"({"transport": {"responseTimeoutS": -1}, "profile": "generic.json", )" + axes + "}",
         "transport.responseTimeoutS: must be a time in seconds > 0 and <= 3600, got -1"},
        {R"({"transport": {"kind": "rtu", "device": "/dev/ttyUSB0", "dataBits": 9}, "profile": "az.json", )" + axes + "}",
         "transport.dataBits: must be an integer in [5, 8], got 9"},
        {R"({"transport": {}, "profile": "generic.json", "axes": [{"name": "X", "stepsPerUnit": 100, "softMin": -10, "softMax": 10, "slave": 1.7}]})",
         "axes[0].slave: must be an integer in [0, 247], got 1.7"},
        {R"({"transport": {}, "profile": "generic.json", "maxRetries": 1e12, )" + axes + "}",
         "maxRetries: must be an integer in [0, 100], got 1000000000000"},
        {R"({"transport": {}, "profile": "generic.json", "streamCapacity": -5, )" + axes + "}",
         "streamCapacity: must be an integer in [1, 16777216], got -5"},
        {R"({"transport": {}, "profile": "generic.json", "stallTimeoutS": 0, )" + axes + "}",
         "stallTimeoutS: must be a time in seconds > 0 and <= 3600, got 0"},
    };
    for (std::size_t k = 0; k < cases.size(); ++k) {
        const std::string path = writeTemp("stage_range" + std::to_string(k) + ".json", cases[k].json);
        try {
            loadModbusStageConfig(path, std::string(QS_RESOURCES_DIR) + "/devices");
            ADD_FAILURE() << "accepted: " << cases[k].json;
        } catch (const FormatError& e) {
            EXPECT_EQ(e.file(), path);
            EXPECT_NE(std::string(e.what()).find(cases[k].expect), std::string::npos) << e.what();
        }
    }
}
