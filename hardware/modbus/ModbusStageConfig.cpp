// loadModbusStageConfig: the stage configuration file (transport, profile, axes, retry policy).
#include "hardware/modbus/ModbusStage.h"

#include "core/common/Error.h"
#include "core/common/Json.h"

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
        if (!v->isNumber()) fail(p + "." + key, "expected a number");
        return v->asNumber();
    };
    const std::string kind = str(*t, "kind", "transport", "tcp");
    if (kind == "tcp") {
        c.transport.kind = ModbusTransport::Kind::Tcp;
        c.transport.host = str(*t, "host", "transport", "127.0.0.1");
        c.transport.port = int(num(*t, "port", "transport", 502));
    } else if (kind == "rtu") {
        c.transport.kind = ModbusTransport::Kind::Rtu;
        c.transport.device = str(*t, "device", "transport", "");
        if (c.transport.device.empty()) fail("transport.device", "required for an RTU transport");
        c.transport.baud = int(num(*t, "baud", "transport", 115200));
        const std::string parity = str(*t, "parity", "transport", "E");
        if (parity != "N" && parity != "E" && parity != "O") fail("transport.parity", "expected \"N\", \"E\" or \"O\"");
        c.transport.parity = parity[0];
        c.transport.dataBits = int(num(*t, "dataBits", "transport", 8));
        c.transport.stopBits = int(num(*t, "stopBits", "transport", 1));
        if (const Json* r = t->find("rs485")) {
            if (!r->isBool()) fail("transport.rs485", "expected true or false");
            c.transport.rs485 = r->asBool();
        }
    } else {
        fail("transport.kind", "expected \"tcp\" or \"rtu\", got \"" + kind + "\"");
    }
    c.transport.responseTimeoutS = num(*t, "responseTimeoutS", "transport", c.transport.responseTimeoutS);
    c.transport.byteTimeoutS = num(*t, "byteTimeoutS", "transport", c.transport.byteTimeoutS);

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
                if (!kv.second.isNumber()) fail("axes[" + std::to_string(i) + "]." + kv.first, "expected an integer");
                (kv.first == "slave" ? b.slave : b.channel) = int(kv.second.asNumber());
            } else {
                copy.set(kv.first, kv.second);
            }
        }
        stripped.push(copy);
        c.bindings.push_back(b);
    }
    c.axes = parseStageAxes(stripped, path);
    c.maxRetries = int(num(j, "maxRetries", "", c.maxRetries));
    c.retryBackoffS = num(j, "retryBackoffS", "", c.retryBackoffS);
    c.reconnectBackoffMaxS = num(j, "reconnectBackoffMaxS", "", c.reconnectBackoffMaxS);
    c.pollPeriodS = num(j, "pollPeriodS", "", c.pollPeriodS);
    c.stallTimeoutS = num(j, "stallTimeoutS", "", c.stallTimeoutS);
    c.streamCapacity = std::size_t(num(j, "streamCapacity", "", double(c.streamCapacity)));
    return c;
}

}  // namespace qs::hw
