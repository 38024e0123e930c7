// loadModbusStageConfig: the stage configuration file (transport, profile, axes, retry policy).
#include "hardware/modbus/ModbusStage.h"

#include "core/common/Error.h"
#include "core/common/Format.h"
#include "core/common/Json.h"

#include <cmath>
#include <set>
#include <string>

namespace qs::hw {

ModbusStageConfig loadModbusStageConfig(const std::string& path, const std::string& profileDir) {
    const Json j = Json::parseFile(path);
    if (!j.isObject()) throw FormatError(path, "", "expected a JSON object");
    ModbusStageConfig c;
    auto fail = [&](const std::string& key, const std::string& why) { throw FormatError(path, key, why); };
    for (const auto& kv : j.asObject()) {
        static const std::set<std::string> known{"transport", "profile", "axes", "maxRetries", "retryBackoffS",
                                                 "reconnectBackoffMaxS", "pollPeriodS", "stallTimeoutS", "streamCapacity"};
        if (!known.count(kv.first)) fail(kv.first, "unknown key");
    }
    const Json* t = j.find("transport");
    if (!t || !t->isObject()) fail("transport", "missing or not an object");
    auto str = [&](const Json& o, const std::string& key, const std::string& p, std::string def) {
        const Json* v = o.find(key);
        if (!v) return def;
        if (!v->isString()) fail(p + "." + key, "expected a string");
        return v->asString();
    };
    auto num = [&](const Json& o, const std::string& key, const std::string& p, double def) {
        const Json* v = o.find(key);
        if (!v) return def;
        if (!v->isNumber()) fail(p.empty() ? key : p + "." + key, "expected a number");
        return v->asNumber();
    };
    auto keyPath = [](const std::string& p, const std::string& key) { return p.empty() ? key : p + "." + key; };
    // An integer in [lo, hi]: a port 70000 or a slave 1.7 was truncated silently before.
    auto integer = [&](const Json& o, const std::string& key, const std::string& p, long long def, long long lo,
                       long long hi) {
        const double v = num(o, key, p, double(def));
        if (!(v >= double(lo) && v <= double(hi)) || v != std::floor(v))
            fail(keyPath(p, key), "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
                                      formatNumber(v, 17));
        return static_cast<long long>(v);
    };
    // A duration in seconds: finite, > 0 (or >= 0 when zero is allowed).
    auto seconds = [&](const Json& o, const std::string& key, const std::string& p, double def, bool zeroOk) {
        const double v = num(o, key, p, def);
        if (!std::isfinite(v) || v < 0.0 || (!zeroOk && v == 0.0) || v > 3600.0)
            fail(keyPath(p, key), std::string("must be a time in seconds ") + (zeroOk ? ">= 0" : "> 0") +
                                      " and <= 3600, got " + formatNumber(v, 17));
        return v;
    };
    const std::string kind = str(*t, "kind", "transport", "tcp");
    if (kind == "tcp") {
        c.transport.kind = ModbusTransport::Kind::Tcp;
        c.transport.host = str(*t, "host", "transport", "127.0.0.1");
        c.transport.port = int(integer(*t, "port", "transport", 502, 1, 65535));
    } else if (kind == "rtu") {
        c.transport.kind = ModbusTransport::Kind::Rtu;
        c.transport.device = str(*t, "device", "transport", "");
        if (c.transport.device.empty()) fail("transport.device", "required for an RTU transport");
        c.transport.baud = int(integer(*t, "baud", "transport", 115200, 1, 100000000));
        const std::string parity = str(*t, "parity", "transport", "E");
        if (parity != "N" && parity != "E" && parity != "O") fail("transport.parity", "expected \"N\", \"E\" or \"O\"");
        c.transport.parity = parity[0];
        c.transport.dataBits = int(integer(*t, "dataBits", "transport", 8, 5, 8));
        c.transport.stopBits = int(integer(*t, "stopBits", "transport", 1, 1, 2));
        if (const Json* r = t->find("rs485")) {
            if (!r->isBool()) fail("transport.rs485", "expected true or false");
            c.transport.rs485 = r->asBool();
        }
    } else {
        fail("transport.kind", "expected \"tcp\" or \"rtu\", got \"" + kind + "\"");
    }
    c.transport.responseTimeoutS = seconds(*t, "responseTimeoutS", "transport", c.transport.responseTimeoutS, false);
    c.transport.byteTimeoutS = seconds(*t, "byteTimeoutS", "transport", c.transport.byteTimeoutS, false);

    const std::string profile = str(j, "profile", "", "");
    if (profile.empty()) fail("profile", "missing (name of a file in " + profileDir + ")");
    c.profile = loadStageProfile(profile.find('/') == std::string::npos ? profileDir + "/" + profile : profile);

    const Json* axes = j.find("axes");
    if (!axes || !axes->isArray()) fail("axes", "missing or not an array");
    Json stripped = Json::array();
    for (std::size_t i = 0; i < axes->size(); ++i) {
        const Json& a = (*axes)[i];
        if (!a.isObject()) fail("axes[" + std::to_string(i) + "]", "expected an object");
        Json copy = Json::object();
        ModbusAxisBinding b;
        for (const auto& kv : a.asObject()) {
            if (kv.first == "slave" || kv.first == "channel") {
                const bool slave = kv.first == "slave";
                (slave ? b.slave : b.channel) =
                    int(integer(a, kv.first, "axes[" + std::to_string(i) + "]", 0, 0, slave ? 247 : 255));
            } else {
                copy.set(kv.first, kv.second);
            }
        }
        stripped.push(copy);
        c.bindings.push_back(b);
    }
    c.axes = parseStageAxes(stripped, path);
    c.maxRetries = int(integer(j, "maxRetries", "", c.maxRetries, 0, 100));
    c.retryBackoffS = seconds(j, "retryBackoffS", "", c.retryBackoffS, true);
    c.reconnectBackoffMaxS = seconds(j, "reconnectBackoffMaxS", "", c.reconnectBackoffMaxS, true);
    c.pollPeriodS = seconds(j, "pollPeriodS", "", c.pollPeriodS, true);
    c.stallTimeoutS = seconds(j, "stallTimeoutS", "", c.stallTimeoutS, false);
    c.streamCapacity = std::size_t(integer(j, "streamCapacity", "", (long long)c.streamCapacity, 1, 1 << 24));
    return c;
}

}  // namespace qs::hw
