#pragma once
/// \file StageSimulatorImpl.h
/// Private to hardware/stagesim: the state of a StageSimulator, shared by StageSimulator.cpp
/// (construction, observers), StageSimDynamics.cpp (axis motion: moves, stops, jogs, watchdog),
/// StageSimRegisters.cpp (register image, writes that start or stop motion, request handling)
/// and StageSimServers.cpp (TCP and RTU server loops).

#include "core/common/Error.h"
#include "hardware/stagesim/StageSimulator.h"

#include <modbus.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

namespace qs::hw {
namespace simdetail {
inline constexpr double kInf = std::numeric_limits<double>::infinity();

inline double secondsSince(std::chrono::steady_clock::time_point t0, std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double>(t - t0).count();
}

inline double floorMod(double x, double m) {
    double r = std::fmod(x, m);
    if (r < 0) r += m;
    return r;
}

struct AxisState {
    SimAxisConfig cfg;
    double pos = 0.0;   ///< unwrapped steps, valid when no move is active
    std::optional<TrapezoidMove> move;
    std::chrono::steady_clock::time_point t0{};
    bool homing = false;
    double tStall = kInf, tAlarm = kInf, tLimit = kInf, limitPos = 0.0;
    std::uint32_t pendingAlarmCode = 0;
    bool stalled = false;
    double stallPos = 0.0;
    bool homed = false;
    std::uint32_t alarm = 0;
    std::uint64_t executed = 0;
    std::optional<StageSimulator::MoveRecord> last;
    std::optional<std::uint64_t> haltRequest;
    std::uint32_t prevCommand = 0;
    std::int64_t lastMoveId = 0;
    std::optional<SimFault> stallFault, alarmFault;
    // Velocity jog (profile jog block): the current move is a jog towards jogTarget while jogging.
    bool jogging = false;
    double jogVelocity = 0.0;                       ///< signed steps/s as commanded
    std::int64_t jogLimitMin = 0, jogLimitMax = 0;  ///< steps
    std::chrono::steady_clock::time_point jogDeadline{};  ///< keep-alive runs out here
    std::uint64_t jogs = 0, jogKeepAlives = 0, jogTimeouts = 0;
};

struct ArmedFault {
    SimFault fault;
    int seen = 0;
};

}  // namespace simdetail

struct StageSimulator::Impl {
    using AxisState = simdetail::AxisState;
    using ArmedFault = simdetail::ArmedFault;
    StageProfile profile;
    std::vector<AxisState> axes;
    std::map<int, modbus_mapping_t*> mappings;

    mutable std::mutex mutex;
    std::condition_variable stopCv;
    std::atomic<bool> stopping{false};
    std::vector<ArmedFault> faults;
    std::uint64_t requestCount = 0, writeCount = 0, connectionCount = 0;

    // servers
    int listenFd = -1;
    modbus_t* listenCtx = nullptr;
    std::thread acceptThread;
    std::mutex clientsMutex;
    struct Client {
        std::thread thread;
        std::shared_ptr<std::atomic<bool>> done;
    };
    std::vector<Client> clientThreads;
    std::set<int> clientFds;
    std::vector<std::thread> rtuThreads;

    ~Impl() {
        for (auto& kv : mappings) modbus_mapping_free(kv.second);
    }

    AxisState& axis(const std::string& name) {
        for (auto& a : axes)
            if (a.cfg.name == name) return a;
        throw InvalidArgument("stage simulator: no axis \"" + name + "\"");
    }
    const AxisState& axis(const std::string& name) const { return const_cast<Impl*>(this)->axis(name); }

    // ------------------------------------------------------------ dynamics (mutex held)
    void update(AxisState& a, Clock::time_point now);
    double current(const AxisState& a, Clock::time_point now) const {
        if (a.stalled) return a.stallPos;
        if (a.move) return a.move->positionAt(simdetail::secondsSince(a.t0, now));
        return a.pos;
    }
    double reported(const AxisState& a, Clock::time_point now) const {
        const double p = current(a, now);
        return a.cfg.wrapSteps > 0 ? simdetail::floorMod(std::round(p), double(a.cfg.wrapSteps)) : std::round(p);
    }
    bool isMoving(const AxisState& a) const { return a.move.has_value(); }

    void startMove(AxisState& a, double target, double v, double acc, double dec, Clock::time_point now,
                   std::uint64_t req, bool homing);

    void halt(AxisState& a, bool immediate, Clock::time_point now, std::uint64_t req);
    /// Starts a velocity jog towards the limit in the direction of `v` (signed steps/s), or keeps
    /// the running one alive (same velocity and limits). A reversal first stops decelerating.
    void startJog(AxisState& a, double v, double acc, double dec, std::int64_t lo, std::int64_t hi, Clock::time_point now);
    /// Keep-alive watchdog: a jog not re-sent before its deadline stops decelerating from there.
    void jogWatchdog(AxisState& a, Clock::time_point now);
    /// Limit switch crossing of the current move (startMove and startJog).
    void planLimitSwitch(AxisState& a, double target);

    // ------------------------------------------------------------ registers (mutex held)
    void put(modbus_mapping_t* m, const ProfileRegister& r, int channel, std::int64_t v) {
        const int addr = r.addressFor(channel);
        if (addr + r.words > m->nb_registers) return;
        encodeWords(v, r.words, profile.wordOrder, &m->tab_registers[addr]);
    }

    void refresh(int slave, Clock::time_point now);

    std::int64_t fieldValue(modbus_mapping_t* m, int blockStart, const MoveBlockField& f, bool isSigned) {
        return decodeWords(&m->tab_registers[blockStart + f.offset], f.words, profile.wordOrder, isSigned);
    }

    void react(int slave, int addr, int count, Clock::time_point now, std::uint64_t req);

    /// A jog block write with a non-zero jogId (StageSimJog.cpp).
    void jogFromBlock(AxisState& a, modbus_mapping_t* m, int block, Clock::time_point now);
    void startFromBlock(AxisState& a, modbus_mapping_t* m, int block, Clock::time_point now, std::uint64_t req);

    // ------------------------------------------------------------ requests
    enum class Outcome { Continue, Close };

    /// Handles one request; `offset` is the libmodbus header length (7 TCP, 1 RTU).
    Outcome handle(modbus_t* ctx, const std::uint8_t* req, int len, int offset, bool rtu);

    /// The write part of modbus_reply for the dropped-answer path.
    static bool storeWrite(modbus_mapping_t* m, int fc, const std::uint8_t* req, int len, int offset, int addr, int count);

    // ------------------------------------------------------------ servers
    void clientLoop(int fd, const std::shared_ptr<std::atomic<bool>>& done);

    void acceptLoop();

    void rtuLoop(int fd);
};

}  // namespace qs::hw
