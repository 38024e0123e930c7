#include "hardware/modbus/StageProfile.h"

#include "core/common/Error.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

namespace qs::hw {

namespace {

class Reader {
public:
    explicit Reader(std::string source) : m_source(std::move(source)) {}

    [[noreturn]] void fail(const std::string& path, const std::string& reason) const {
        throw FormatError(m_source, path, reason);
    }

    const Json& need(const Json& obj, const std::string& path, const std::string& key) const {
        if (!obj.isObject()) fail(path, "expected an object");
        const Json* v = obj.find(key);
        if (!v) fail(join(path, key), "missing required key");
        return *v;
    }
    const Json* opt(const Json& obj, const std::string& key) const { return obj.find(key); }

    static std::string join(const std::string& path, const std::string& key) {
        return path.empty() ? key : path + "." + key;
    }

    void onlyKeys(const Json& obj, const std::string& path, const std::set<std::string>& keys) const {
        if (!obj.isObject()) fail(path, "expected an object");
        for (const auto& kv : obj.asObject())
            if (!keys.count(kv.first)) fail(join(path, kv.first), "unknown key");
    }

    /// Integers may be numbers or strings "0x1F" / "31" (JSON has no hex literals).
    std::int64_t integer(const Json& v, const std::string& path, std::int64_t lo, std::int64_t hi) const {
        std::int64_t x = 0;
        if (v.isNumber()) {
            double d = v.asNumber();
            if (std::floor(d) != d) fail(path, "expected an integer, got " + v.dump());
            x = std::int64_t(d);
        } else if (v.isString()) {
            const std::string& s = v.asString();
            char* end = nullptr;
            long long parsed = std::strtoll(s.c_str(), &end, 0);
            if (s.empty() || *end != '\0') fail(path, "expected an integer or a \"0x..\" string, got \"" + s + "\"");
            x = parsed;
        } else {
            fail(path, std::string("expected an integer, got ") + Json::typeName(v.type()));
        }
        if (x < lo || x > hi)
            fail(path, "value " + std::to_string(x) + " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
        return x;
    }
    std::string string(const Json& v, const std::string& path) const {
        if (!v.isString()) fail(path, std::string("expected a string, got ") + Json::typeName(v.type()));
        return v.asString();
    }
    bool boolean(const Json& v, const std::string& path) const {
        if (!v.isBool()) fail(path, std::string("expected true or false, got ") + Json::typeName(v.type()));
        return v.asBool();
    }
    double number(const Json& v, const std::string& path) const {
        if (!v.isNumber()) fail(path, std::string("expected a number, got ") + Json::typeName(v.type()));
        return v.asNumber();
    }

    ProfileRegister reg(const Json& j, const std::string& path, std::set<std::string> extra = {}) const {
        extra.insert({"address", "axisStride", "words"});
        onlyKeys(j, path, extra);
        ProfileRegister r;
        r.address = int(integer(need(j, path, "address"), join(path, "address"), 0, 65535));
        if (const Json* s = opt(j, "axisStride")) r.axisStride = int(integer(*s, join(path, "axisStride"), 0, 4096));
        if (const Json* w = opt(j, "words")) r.words = int(integer(*w, join(path, "words"), 1, 2));
        return r;
    }

    ProfileBitRegister bitReg(const Json& j, const std::string& path, const std::vector<std::string>& required,
                              const std::set<std::string>& allowed, std::set<std::string> extra = {}) const {
        extra.insert("bits");
        ProfileBitRegister r;
        static_cast<ProfileRegister&>(r) = reg(j, path, extra);
        const Json& bits = need(j, path, "bits");
        const std::string bpath = join(path, "bits");
        onlyKeys(bits, bpath, allowed);
        for (const auto& kv : bits.asObject())
            r.bits[kv.first] = int(integer(kv.second, join(bpath, kv.first), 0, 16 * r.words - 1));
        for (const auto& name : required)
            if (!r.has(name)) fail(join(bpath, name), "missing required bit");
        return r;
    }

private:
    std::string m_source;
};

JogBlock parseJogBlock(const Reader& rd, const Json& jb) {
    const std::string path = "jogBlock";
    rd.onlyKeys(jb, path, {"address", "axisStride", "length", "keepAliveTimeoutMs", "fields"});
    JogBlock b;
    b.address = int(rd.integer(rd.need(jb, path, "address"), path + ".address", 0, 65535));
    if (const Json* s = rd.opt(jb, "axisStride")) b.axisStride = int(rd.integer(*s, path + ".axisStride", 0, 4096));
    b.length = int(rd.integer(rd.need(jb, path, "length"), path + ".length", 1, 123));
    const std::int64_t ms = rd.integer(rd.need(jb, path, "keepAliveTimeoutMs"), path + ".keepAliveTimeoutMs", 20, 10000);
    b.keepAliveTimeoutS = double(ms) / 1000.0;
    const Json& fields = rd.need(jb, path, "fields");
    if (!fields.isObject()) rd.fail(path + ".fields", "expected an object");
    static const std::vector<std::string> required{"velocity", "accel", "decel", "limitMin", "limitMax", "jogId"};
    std::vector<std::pair<std::string, MoveBlockField>> ordered;
    for (const auto& kv : fields.asObject()) {
        const std::string fp = path + ".fields." + kv.first;
        if (std::find(required.begin(), required.end(), kv.first) == required.end()) rd.fail(fp, "unknown jog block field");
        rd.onlyKeys(kv.second, fp, {"offset", "words", "scale"});
        MoveBlockField f;
        f.offset = int(rd.integer(rd.need(kv.second, fp, "offset"), fp + ".offset", 0, 122));
        if (const Json* w = rd.opt(kv.second, "words")) f.words = int(rd.integer(*w, fp + ".words", 1, 2));
        if (const Json* sc = rd.opt(kv.second, "scale")) {
            f.scale = rd.number(*sc, fp + ".scale");
            if (!(f.scale > 0.0)) rd.fail(fp + ".scale", "must be > 0");
        }
        if (f.offset + f.words > b.length)
            rd.fail(fp + ".offset", "field lies outside the block of length " + std::to_string(b.length));
        for (const auto& other : ordered)
            if (f.offset < other.second.offset + other.second.words && other.second.offset < f.offset + f.words)
                rd.fail(fp + ".offset", "field overlaps \"" + other.first + "\"");
        ordered.emplace_back(kv.first, f);
        b.fields[kv.first] = f;
    }
    for (const auto& name : required)
        if (!b.fields.count(name)) rd.fail(path + ".fields." + name, "missing required field");
    return b;
}

std::string hex4(int v) {
    char buf[16];
    std::snprintf(buf, sizeof buf, "0x%04X", unsigned(v));
    return buf;
}

}  // namespace

std::string StageProfile::alarmText(std::uint32_t code) const {
    auto it = alarms.find(code);
    if (it != alarms.end()) return it->second;
    char buf[32];
    std::snprintf(buf, sizeof buf, "unknown alarm 0x%02X", unsigned(code));
    return buf;
}

int StageProfile::registerSpan(int channels) const {
    int c = std::max(channels, 1) - 1;
    int hi = moveBlockAddress + moveBlockStride * c + moveBlockLength;
    auto upd = [&](const ProfileRegister& r) { hi = std::max(hi, r.addressFor(c) + r.words); };
    upd(command);
    upd(position);
    upd(flags);
    upd(alarmCode);
    if (lastMoveId) upd(*lastMoveId);
    if (jog) hi = std::max(hi, jog->addressFor(c) + jog->length);
    return hi;
}

StageProfile parseStageProfile(const Json& j, const std::string& source) {
    Reader rd(source);
    StageProfile p;
    p.source = source;
    rd.onlyKeys(j, "", {"name", "description", "verification", "wordOrder", "moveBlock", "moveTypes", "command",
                        "status", "poll", "outputs", "alarms", "simulator", "jogBlock"});
    p.name = rd.string(rd.need(j, "", "name"), "name");
    if (const Json* d = rd.opt(j, "description")) p.description = rd.string(*d, "description");

    const std::string wo = rd.string(rd.need(j, "", "wordOrder"), "wordOrder");
    if (wo == "highFirst") p.wordOrder = WordOrder::HighFirst;
    else if (wo == "lowFirst") p.wordOrder = WordOrder::LowFirst;
    else rd.fail("wordOrder", "expected \"highFirst\" or \"lowFirst\", got \"" + wo + "\"");

    // ---- move block
    const Json& mb = rd.need(j, "", "moveBlock");
    rd.onlyKeys(mb, "moveBlock", {"address", "axisStride", "length", "startField", "fields"});
    p.moveBlockAddress = int(rd.integer(rd.need(mb, "moveBlock", "address"), "moveBlock.address", 0, 65535));
    if (const Json* s = rd.opt(mb, "axisStride")) p.moveBlockStride = int(rd.integer(*s, "moveBlock.axisStride", 0, 4096));
    p.moveBlockLength = int(rd.integer(rd.need(mb, "moveBlock", "length"), "moveBlock.length", 1, 123));
    p.startField = rd.string(rd.need(mb, "moveBlock", "startField"), "moveBlock.startField");
    const Json& fields = rd.need(mb, "moveBlock", "fields");
    if (!fields.isObject()) rd.fail("moveBlock.fields", "expected an object");
    static const std::set<std::string> knownFields{"dataNumber", "type", "position", "speed", "accel",
                                                   "decel", "current", "trigger", "moveId"};
    std::vector<std::pair<std::string, MoveBlockField>> ordered;
    for (const auto& kv : fields.asObject()) {
        const std::string path = "moveBlock.fields." + kv.first;
        if (!knownFields.count(kv.first)) rd.fail(path, "unknown move block field");
        rd.onlyKeys(kv.second, path, {"offset", "words", "value", "scale"});
        MoveBlockField f;
        f.offset = int(rd.integer(rd.need(kv.second, path, "offset"), path + ".offset", 0, 122));
        if (const Json* w = rd.opt(kv.second, "words")) f.words = int(rd.integer(*w, path + ".words", 1, 2));
        if (const Json* v = rd.opt(kv.second, "value")) f.value = rd.integer(*v, path + ".value", -2147483648LL, 4294967295LL);
        if (const Json* s = rd.opt(kv.second, "scale")) {
            f.scale = rd.number(*s, path + ".scale");
            if (!(f.scale > 0.0)) rd.fail(path + ".scale", "must be > 0");
        }
        if (f.offset + f.words > p.moveBlockLength)
            rd.fail(path + ".offset", "field (words " + std::to_string(f.offset) + ".." +
                                          std::to_string(f.offset + f.words - 1) + ") lies outside the block of length " +
                                          std::to_string(p.moveBlockLength));
        for (const auto& other : ordered) {
            const MoveBlockField& o = other.second;
            if (f.offset < o.offset + o.words && o.offset < f.offset + f.words)
                rd.fail(path + ".offset", "field overlaps \"" + other.first + "\" (words " + std::to_string(o.offset) +
                                              ".." + std::to_string(o.offset + o.words - 1) + ")");
        }
        ordered.emplace_back(kv.first, f);
        p.moveFields[kv.first] = f;
    }
    for (const char* req : {"type", "position", "speed", "accel", "decel"})
        if (!p.moveFields.count(req)) rd.fail(std::string("moveBlock.fields.") + req, "missing required field");
    for (const char* fixed : {"type", "position", "speed", "accel", "decel", "moveId"})
        if (p.moveFields.count(fixed) && p.moveFields[fixed].value)
            rd.fail(std::string("moveBlock.fields.") + fixed + ".value", "this field is computed per move and cannot be constant");
    if (!p.moveFields.count(p.startField))
        rd.fail("moveBlock.startField", "names \"" + p.startField + "\", which is not a field of the block");
    if (p.startField != "moveId" && !p.moveFields[p.startField].value)
        rd.fail("moveBlock.fields." + p.startField + ".value", "the start field needs a non-zero constant value");
    if (p.startField != "moveId" && p.moveFields[p.startField].value == 0)
        rd.fail("moveBlock.fields." + p.startField + ".value", "the start field's value must be non-zero");

    // ---- move types
    const Json& mt = rd.need(j, "", "moveTypes");
    rd.onlyKeys(mt, "moveTypes", {"absolute", "incremental", "wrapShortest", "wrapForward", "wrapReverse"});
    for (const auto& kv : mt.asObject()) p.moveTypes[kv.first] = rd.integer(kv.second, "moveTypes." + kv.first, 0, 65535);
    for (const char* req : {"absolute", "incremental"})
        if (!p.moveTypes.count(req)) rd.fail(std::string("moveTypes.") + req, "missing required move type");
    {
        std::map<std::int64_t, std::string> seen;
        for (const auto& kv : p.moveTypes) {
            auto [it, fresh] = seen.emplace(kv.second, kv.first);
            if (!fresh) rd.fail("moveTypes." + kv.first, "code " + std::to_string(kv.second) + " is also used by \"" + it->second + "\"");
        }
    }

    // ---- command register
    const Json& cmd = rd.need(j, "", "command");
    p.command = rd.bitReg(cmd, "command", {"home", "stop", "emergencyStop", "alarmReset"},
                          {"start", "home", "stop", "emergencyStop", "alarmReset"}, {"selfClearing"});
    if (const Json* sc = rd.opt(cmd, "selfClearing")) p.commandSelfClearing = rd.boolean(*sc, "command.selfClearing");
    {
        std::map<int, std::string> seen;
        for (const auto& kv : p.command.bits) {
            auto [it, fresh] = seen.emplace(kv.second, kv.first);
            bool stopPair = (kv.first == "stop" && it->second == "emergencyStop") ||
                            (kv.first == "emergencyStop" && it->second == "stop");
            if (!fresh && !stopPair)
                rd.fail("command.bits." + kv.first, "bit " + std::to_string(kv.second) + " is also used by \"" + it->second + "\"");
        }
    }

    // ---- status
    const Json& st = rd.need(j, "", "status");
    rd.onlyKeys(st, "status", {"position", "flags", "alarmCode", "lastMoveId"});
    p.position = rd.reg(rd.need(st, "status", "position"), "status.position");
    p.flags = rd.bitReg(rd.need(st, "status", "flags"), "status.flags", {"moving", "inPosition", "alarm"},
                        {"moving", "inPosition", "homed", "ready", "alarm", "limitPlus", "limitMinus"});
    {
        std::map<int, std::string> seen;
        for (const auto& kv : p.flags.bits) {
            auto [it, fresh] = seen.emplace(kv.second, kv.first);
            if (!fresh) rd.fail("status.flags.bits." + kv.first, "bit " + std::to_string(kv.second) + " is also used by \"" + it->second + "\"");
        }
    }
    p.alarmCode = rd.reg(rd.need(st, "status", "alarmCode"), "status.alarmCode");
    if (const Json* lm = rd.opt(st, "lastMoveId")) p.lastMoveId = rd.reg(*lm, "status.lastMoveId");
    if (p.startField == "moveId" && !p.lastMoveId)
        rd.fail("status.lastMoveId", "required when moveBlock.startField is \"moveId\"");
    if (p.lastMoveId && !p.moveFields.count("moveId"))
        rd.fail("status.lastMoveId", "needs a \"moveId\" field in moveBlock.fields");

    // Registers of one channel must not overlap each other.
    {
        struct Span { std::string key; int lo, hi; };
        std::vector<Span> spans{{"moveBlock", p.moveBlockAddress, p.moveBlockAddress + p.moveBlockLength},
                                {"command", p.command.address, p.command.address + p.command.words},
                                {"status.position", p.position.address, p.position.address + p.position.words},
                                {"status.flags", p.flags.address, p.flags.address + p.flags.words},
                                {"status.alarmCode", p.alarmCode.address, p.alarmCode.address + p.alarmCode.words}};
        if (p.lastMoveId) spans.push_back({"status.lastMoveId", p.lastMoveId->address, p.lastMoveId->address + p.lastMoveId->words});
        if (const Json* jb = rd.opt(j, "jogBlock")) {
            p.jog = parseJogBlock(rd, *jb);
            spans.push_back({"jogBlock", p.jog->address, p.jog->address + p.jog->length});
        }
        for (std::size_t a = 0; a < spans.size(); ++a)
            for (std::size_t b = 0; b < a; ++b)
                if (spans[a].lo < spans[b].hi && spans[b].lo < spans[a].hi)
                    rd.fail(spans[a].key + ".address", "registers " + hex4(spans[a].lo) + ".." + hex4(spans[a].hi - 1) +
                                                           " overlap " + spans[b].key + " (" + hex4(spans[b].lo) + ".." +
                                                           hex4(spans[b].hi - 1) + ")");
    }

    if (const Json* poll = rd.opt(j, "poll")) {
        rd.onlyKeys(*poll, "poll", {"mergeGap"});
        if (const Json* g = rd.opt(*poll, "mergeGap")) p.pollMergeGap = int(rd.integer(*g, "poll.mergeGap", 0, 120));
    }

    if (const Json* outs = rd.opt(j, "outputs")) {
        if (!outs->isObject()) rd.fail("outputs", "expected an object");
        for (const auto& kv : outs->asObject()) {
            const std::string path = "outputs." + kv.first;
            rd.onlyKeys(kv.second, path, {"kind", "address", "bit", "axis"});
            ProfileOutput o;
            const std::string kind = rd.string(rd.need(kv.second, path, "kind"), path + ".kind");
            if (kind == "coil") {
                o.kind = ProfileOutput::Kind::Coil;
                o.address = int(rd.integer(rd.need(kv.second, path, "address"), path + ".address", 0, 65535));
            } else if (kind == "commandBit") {
                o.kind = ProfileOutput::Kind::CommandBit;
                o.bit = int(rd.integer(rd.need(kv.second, path, "bit"), path + ".bit", 0, 16 * p.command.words - 1));
                for (const auto& b : p.command.bits)
                    if (b.second == o.bit) rd.fail(path + ".bit", "bit " + std::to_string(o.bit) + " is the command bit \"" + b.first + "\"");
            } else {
                rd.fail(path + ".kind", "expected \"coil\" or \"commandBit\", got \"" + kind + "\"");
            }
            if (const Json* a = rd.opt(kv.second, "axis")) o.axis = int(rd.integer(*a, path + ".axis", 0, 63));
            p.outputs[kv.first] = o;
        }
    }

    if (const Json* al = rd.opt(j, "alarms")) {
        if (!al->isObject()) rd.fail("alarms", "expected an object of \"code\": \"text\"");
        for (const auto& kv : al->asObject()) {
            const std::string path = "alarms." + kv.first;
            std::int64_t code = rd.integer(Json(kv.first), path, 1, 0xFFFFFFFFLL);
            p.alarms[std::uint32_t(code)] = rd.string(kv.second, path);
        }
    }

    if (const Json* sim = rd.opt(j, "simulator")) {
        rd.onlyKeys(*sim, "simulator", {"overtravelAlarm", "injectedAlarm", "dataAlarm"});
        if (const Json* v = rd.opt(*sim, "overtravelAlarm")) p.simOvertravelAlarm = std::uint32_t(rd.integer(*v, "simulator.overtravelAlarm", 1, 0xFFFF));
        if (const Json* v = rd.opt(*sim, "injectedAlarm")) p.simInjectedAlarm = std::uint32_t(rd.integer(*v, "simulator.injectedAlarm", 1, 0xFFFF));
        if (const Json* v = rd.opt(*sim, "dataAlarm")) p.simDataAlarm = std::uint32_t(rd.integer(*v, "simulator.dataAlarm", 1, 0xFFFF));
    }
    return p;
}

StageProfile loadStageProfile(const std::string& path) {
    return parseStageProfile(Json::parseFile(path), path);
}

std::pair<int, int> defaultBinding(const StageProfile& p, std::size_t i) {
    const bool perSlave = p.moveBlockStride == 0 && p.command.axisStride == 0 && p.position.axisStride == 0 &&
                          p.flags.axisStride == 0 && p.alarmCode.axisStride == 0;
    return perSlave ? std::pair<int, int>{int(i) + 1, 0} : std::pair<int, int>{1, int(i)};
}

void encodeWords(std::int64_t value, int words, WordOrder order, std::uint16_t* out) {
    const auto u = std::uint32_t(value);
    if (words == 1) {
        out[0] = std::uint16_t(u & 0xFFFF);
        return;
    }
    const auto hi = std::uint16_t(u >> 16), lo = std::uint16_t(u & 0xFFFF);
    out[0] = order == WordOrder::HighFirst ? hi : lo;
    out[1] = order == WordOrder::HighFirst ? lo : hi;
}

std::int64_t decodeWords(const std::uint16_t* in, int words, WordOrder order, bool isSigned) {
    if (words == 1) return isSigned ? std::int64_t(std::int16_t(in[0])) : std::int64_t(in[0]);
    const std::uint32_t hi = order == WordOrder::HighFirst ? in[0] : in[1];
    const std::uint32_t lo = order == WordOrder::HighFirst ? in[1] : in[0];
    const std::uint32_t u = (hi << 16) | lo;
    return isSigned ? std::int64_t(std::int32_t(u)) : std::int64_t(u);
}

}  // namespace qs::hw
