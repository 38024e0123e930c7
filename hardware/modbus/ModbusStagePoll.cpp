// ModbusStage: polling (merged read spans, status, stall detection, position stream).
#include "hardware/modbus/ModbusStageImpl.h"

#include <cmath>
#include <set>

namespace qs::hw {

using Clock = std::chrono::steady_clock;

void ModbusStage::Impl::buildSpans(const std::vector<StageAxisConfig>& axes, int mergeGap) {
    const StageProfile& p = cfg.profile;
    spans.clear();
    std::map<int, std::vector<std::pair<std::pair<int, int>, std::string>>> bySlave;
    std::map<int, int> maxChannel;
    for (std::size_t i = 0; i < axes.size(); ++i) {
        const auto& b = cfg.bindings[i];
        auto add = [&](const ProfileRegister& r) {
            bySlave[b.slave].push_back({{r.addressFor(b.channel), r.addressFor(b.channel) + r.words}, axes[i].name});
        };
        add(p.position);
        add(p.flags);
        add(p.alarmCode);
        if (p.lastMoveId) add(*p.lastMoveId);
        maxChannel[b.slave] = std::max(maxChannel[b.slave], b.channel);
    }
    for (auto& kv : bySlave) {
        auto& v = kv.second;
        std::sort(v.begin(), v.end());
        ReadSpan cur{kv.first, v[0].first.first, v[0].first.second - v[0].first.first, v[0].second};
        std::set<std::string> names{v[0].second};
        auto flush = [&] {
            cur.label.clear();
            for (const auto& n : names) cur.label += (cur.label.empty() ? "" : ",") + n;
            spans.push_back(cur);
        };
        for (std::size_t k = 1; k < v.size(); ++k) {
            const int lo = v[k].first.first, hi = v[k].first.second;
            const int curHi = cur.address + cur.count;
            if (lo - curHi <= mergeGap && std::max(hi, curHi) - cur.address <= 125) {
                cur.count = std::max(hi, curHi) - cur.address;
                names.insert(v[k].second);
            } else {
                flush();
                cur = ReadSpan{kv.first, lo, hi - lo, v[k].second};
                names = {v[k].second};
            }
        }
        flush();
        image[kv.first].assign(std::size_t(p.registerSpan(maxChannel[kv.first] + 1)), 0);
    }
}

/// Reads all axes and publishes the status and a position sample. Returns false (and
/// publishes the failure) when the link failed after all retries.
bool ModbusStage::Impl::pollOnce(const std::vector<StageAxisConfig>& axes) {
    std::uint64_t seqAtStart;
    {
        std::lock_guard<std::mutex> lock(sMutex);
        seqAtStart = commandSeq;
    }
    const auto t0 = Clock::now();
    auto readAll = [&] {
        for (const ReadSpan& s : spans) {
            std::vector<std::uint16_t> v = read(s, true);
            std::copy(v.begin(), v.end(), image[s.slave].begin() + s.address);
        }
    };
    try {
        try {
            readAll();
        } catch (const ModbusExceptionError& e) {
            // A device that maps only the documented registers refuses a read across the unused
            // words between them (generic map: 0x0005-0x0007 of each channel): read the
            // documented registers only, from now on (one request per contiguous run).
            if (e.exceptionCode() != 0x02 || spansSplit) throw;
            const std::size_t merged = spans.size();
            buildSpans(axes, 0);
            spansSplit = true;
            if (spans.size() == merged) throw;  // nothing was merged across a gap: a real refusal
            readAll();
        }
    } catch (const ModbusError& e) {
        ++pollFailures;
        {
            std::lock_guard<std::mutex> lock(sMutex);
            status.connected = false;
            status.commError = e.what();
            ++status.generation;
            statusSeq = seqAtStart;
        }
        sCv.notify_all();
        return false;
    }
    const auto t1 = Clock::now();
    const StageProfile& p = cfg.profile;
    StageStatus st;
    st.timestamp = t0 + (t1 - t0) / 2;
    st.connected = true;
    st.axes.resize(axes.size());
    StagePositionSample sample;
    sample.timestamp = st.timestamp;
    sample.roundTripS = std::chrono::duration<double>(t1 - t0).count();
    sample.positions.resize(axes.size());
    for (std::size_t i = 0; i < axes.size(); ++i) {
        const auto& b = cfg.bindings[i];
        AxisStatus& a = st.axes[i];
        const std::int64_t steps = regValue(b.slave, p.position, b.channel, true);
        const std::uint32_t flags = std::uint32_t(regValue(b.slave, p.flags, b.channel, false));
        auto bit = [&](const char* name) { return p.flags.has(name) && ((flags >> p.flags.bit(name)) & 1u); };
        a.position = axes[i].fromSteps(double(steps));
        a.moving = bit("moving");
        a.inPosition = bit("inPosition") && !a.moving;
        a.homed = bit("homed");
        a.limitPlus = bit("limitPlus");
        a.limitMinus = bit("limitMinus");
        a.alarmCode = std::uint32_t(regValue(b.slave, p.alarmCode, b.channel, false));
        a.alarm = bit("alarm") || a.alarmCode != 0;
        if (a.alarm) a.alarmText = p.alarmText(a.alarmCode);
        if (p.lastMoveId) lastMoveIdRead[i] = regValue(b.slave, *p.lastMoveId, b.channel, false);
        // Stall: "moving" while the position does not change.
        if (!a.moving || std::fabs(double(steps) - lastSteps[i]) >= 1.0) {
            lastSteps[i] = double(steps);
            lastChange[i] = t1;
        } else if (std::chrono::duration<double>(t1 - lastChange[i]).count() > cfg.stallTimeoutS) {
            a.stalled = true;
        }
        sample.positions[i] = a.position;
    }
    needResync = false;
    ++polls;
    {
        std::lock_guard<std::mutex> lock(sMutex);
        for (std::size_t i = 0; i < axes.size(); ++i) {
            if (st.axes[i].alarm) commandedFromFeedback[i] = true;
            if (commandedFromFeedback[i] && !st.axes[i].moving) {
                commanded[i] = st.axes[i].position;
                commandedFromFeedback[i] = false;
            }
        }
        st.generation = status.generation + 1;
        status = std::move(st);
        statusSeq = seqAtStart;
    }
    sCv.notify_all();
    stream.push(sample);
    {
        std::lock_guard<std::mutex> lock(cbMutex);
        if (callback) callback(sample);
    }
    return true;
}

}  // namespace qs::hw
