#include "hardware/stagesim/StageSimulatorImpl.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <limits>
#include <map>
#include <mutex>
#include <set>
#include <thread>

namespace qs::hw {

using Clock = StageSimulator::Clock;
using simdetail::AxisState;

std::vector<SimAxisConfig> makeSimAxes(const StageProfile& profile, const std::vector<std::string>& names,
                                       std::int64_t stepsPerRevolution, double linearTravelSteps) {
    std::vector<SimAxisConfig> out;
    for (std::size_t i = 0; i < names.size(); ++i) {
        SimAxisConfig a;
        a.name = names[i];
        const auto [slave, channel] = defaultBinding(profile, i);
        a.slave = slave;
        a.channel = channel;
        const char c = names[i].empty() ? '?' : names[i][0];
        if (c == 'A' || c == 'B' || c == 'C') {
            a.wrapSteps = stepsPerRevolution;
        } else {
            a.minSteps = -linearTravelSteps;
            a.maxSteps = linearTravelSteps;
        }
        out.push_back(a);
    }
    return out;
}


StageSimulator::StageSimulator(StageProfile profile, std::vector<SimAxisConfig> axes, std::vector<SimFault> faults)
    : m_impl(std::make_unique<Impl>()) {
    Impl& m = *m_impl;
    m.profile = std::move(profile);
    std::map<int, int> maxChannel;
    std::set<std::pair<int, int>> used;
    std::set<std::string> names;
    for (const auto& c : axes) {
        if (!names.insert(c.name).second) throw InvalidArgument("stage simulator: duplicate axis \"" + c.name + "\"");
        if (!used.insert({c.slave, c.channel}).second)
            throw InvalidArgument("stage simulator: axis " + c.name + " shares slave/channel with another axis");
        if (c.slave < 1 || c.slave > 247) throw InvalidArgument("stage simulator: axis " + c.name + ": slave must be 1..247");
        AxisState s;
        s.cfg = c;
        s.pos = c.initialSteps;
        s.homed = c.startHomed;
        m.axes.push_back(s);
        maxChannel[c.slave] = std::max(maxChannel[c.slave], c.channel);
    }
    for (const auto& kv : maxChannel) {
        const int regs = std::max(m.profile.registerSpan(kv.second + 1), 1);
        modbus_mapping_t* map = modbus_mapping_new(64, 0, regs, 0);
        if (!map) throw DeviceError(std::string("stage simulator: cannot allocate the register map: ") + modbus_strerror(errno));
        m.mappings[kv.first] = map;
    }
    for (const auto& f : faults) injectFault(f);
}

StageSimulator::~StageSimulator() { stop(); }

int StageSimulator::listenTcp(const std::string& host, int port) {
    Impl& m = *m_impl;
    if (m.listenFd >= 0) throw InvalidArgument("stage simulator: already listening");
    m.listenCtx = modbus_new_tcp(host.c_str(), port);
    if (!m.listenCtx) throw DeviceError("stage simulator: modbus_new_tcp(" + host + "): " + modbus_strerror(errno));
    m.listenFd = modbus_tcp_listen(m.listenCtx, 16);
    if (m.listenFd < 0) {
        const int e = errno;
        modbus_free(m.listenCtx);
        m.listenCtx = nullptr;
        throw DeviceError("stage simulator: cannot listen on " + host + ":" + std::to_string(port) + ": " + modbus_strerror(e));
    }
    sockaddr_in addr{};
    socklen_t len = sizeof addr;
    if (::getsockname(m.listenFd, reinterpret_cast<sockaddr*>(&addr), &len) != 0)
        throw DeviceError(std::string("stage simulator: getsockname: ") + std::strerror(errno));
    m.acceptThread = std::thread([&m] { m.acceptLoop(); });
    return ntohs(addr.sin_port);
}

void StageSimulator::serveRtu(int fd) {
    if (fd < 0) throw InvalidArgument("stage simulator: invalid RTU file descriptor");
    Impl& m = *m_impl;
    m.rtuThreads.emplace_back([&m, fd] { m.rtuLoop(fd); });
}

void StageSimulator::stop() {
    Impl& m = *m_impl;
    {
        std::lock_guard<std::mutex> lock(m.mutex);
        m.stopping = true;
    }
    m.stopCv.notify_all();
    if (m.listenFd >= 0) ::shutdown(m.listenFd, SHUT_RDWR);
    if (m.acceptThread.joinable()) m.acceptThread.join();
    {
        std::lock_guard<std::mutex> lock(m.clientsMutex);
        for (int fd : m.clientFds) ::shutdown(fd, SHUT_RDWR);
    }
    std::vector<Impl::Client> threads;
    {
        std::lock_guard<std::mutex> lock(m.clientsMutex);
        threads.swap(m.clientThreads);
    }
    for (auto& t : threads) t.thread.join();
    for (auto& t : m.rtuThreads) t.join();
    m.rtuThreads.clear();
    if (m.listenFd >= 0) {
        ::close(m.listenFd);
        m.listenFd = -1;
    }
    if (m.listenCtx) {
        modbus_free(m.listenCtx);
        m.listenCtx = nullptr;
    }
}

void StageSimulator::injectFault(const SimFault& f) {
    Impl& m = *m_impl;
    std::lock_guard<std::mutex> lock(m.mutex);
    if (f.kind == SimFault::Kind::StallAxis) m.axis(f.axis).stallFault = f;
    else if (f.kind == SimFault::Kind::AlarmMidMove) m.axis(f.axis).alarmFault = f;
    else m.faults.push_back({f, 0});
}

std::uint64_t StageSimulator::requests() const {
    std::lock_guard<std::mutex> lock(m_impl->mutex);
    return m_impl->requestCount;
}
std::uint64_t StageSimulator::writes() const {
    std::lock_guard<std::mutex> lock(m_impl->mutex);
    return m_impl->writeCount;
}
std::uint64_t StageSimulator::connections() const {
    std::lock_guard<std::mutex> lock(m_impl->mutex);
    return m_impl->connectionCount;
}
std::uint64_t StageSimulator::executedMoves() const {
    std::lock_guard<std::mutex> lock(m_impl->mutex);
    std::uint64_t n = 0;
    for (const auto& a : m_impl->axes) n += a.executed;
    return n;
}
std::uint64_t StageSimulator::executedMoves(const std::string& axis) const {
    std::lock_guard<std::mutex> lock(m_impl->mutex);
    return m_impl->axis(axis).executed;
}
double StageSimulator::positionSteps(const std::string& axis) const {
    std::lock_guard<std::mutex> lock(m_impl->mutex);
    AxisState& a = m_impl->axis(axis);
    const auto now = Clock::now();
    m_impl->update(a, now);
    return m_impl->reported(a, now);
}
bool StageSimulator::moving(const std::string& axis) const {
    std::lock_guard<std::mutex> lock(m_impl->mutex);
    AxisState& a = m_impl->axis(axis);
    m_impl->update(a, Clock::now());
    return m_impl->isMoving(a);
}
bool StageSimulator::homed(const std::string& axis) const {
    std::lock_guard<std::mutex> lock(m_impl->mutex);
    AxisState& a = m_impl->axis(axis);
    m_impl->update(a, Clock::now());
    return a.homed;
}
std::uint32_t StageSimulator::alarmCode(const std::string& axis) const {
    std::lock_guard<std::mutex> lock(m_impl->mutex);
    AxisState& a = m_impl->axis(axis);
    m_impl->update(a, Clock::now());
    return a.alarm;
}
std::optional<StageSimulator::MoveRecord> StageSimulator::lastMove(const std::string& axis) const {
    std::lock_guard<std::mutex> lock(m_impl->mutex);
    return m_impl->axis(axis).last;
}
std::optional<std::uint64_t> StageSimulator::lastHaltRequest(const std::string& axis) const {
    std::lock_guard<std::mutex> lock(m_impl->mutex);
    return m_impl->axis(axis).haltRequest;
}
double StageSimulator::velocityStepsPerS(const std::string& axis) const {
    std::lock_guard<std::mutex> lock(m_impl->mutex);
    AxisState& a = m_impl->axis(axis);
    const auto now = Clock::now();
    m_impl->update(a, now);
    if (!a.move || a.stalled) return 0.0;
    return a.move->velocityAt(simdetail::secondsSince(a.t0, now));
}
bool StageSimulator::jogging(const std::string& axis) const {
    std::lock_guard<std::mutex> lock(m_impl->mutex);
    AxisState& a = m_impl->axis(axis);
    m_impl->update(a, Clock::now());
    return a.jogging;
}
StageSimulator::JogCounters StageSimulator::jogCounters(const std::string& axis) const {
    std::lock_guard<std::mutex> lock(m_impl->mutex);
    AxisState& a = m_impl->axis(axis);
    m_impl->update(a, Clock::now());
    return {a.jogs, a.jogKeepAlives, a.jogTimeouts};
}
std::optional<StageSimulator::MoveRecord> StageSimulator::currentMotion(const std::string& axis) const {
    std::lock_guard<std::mutex> lock(m_impl->mutex);
    AxisState& a = m_impl->axis(axis);
    m_impl->update(a, Clock::now());
    if (!a.move) return std::nullopt;
    return MoveRecord{a.t0, *a.move, 0};
}
bool StageSimulator::output(const std::string& name) const {
    const Impl& m = *m_impl;
    auto it = m.profile.outputs.find(name);
    if (it == m.profile.outputs.end()) throw InvalidArgument("stage simulator: no output \"" + name + "\"");
    std::lock_guard<std::mutex> lock(m.mutex);
    const ProfileOutput& o = it->second;
    if (std::size_t(o.axis) >= m.axes.size()) return false;
    const AxisState& a = m.axes[std::size_t(o.axis)];
    modbus_mapping_t* map = m.mappings.at(a.cfg.slave);
    if (o.kind == ProfileOutput::Kind::Coil) return o.address < map->nb_bits && map->tab_bits[o.address] != 0;
    const int c = m.profile.command.addressFor(a.cfg.channel);
    const auto v = std::uint32_t(decodeWords(&map->tab_registers[c], m.profile.command.words, m.profile.wordOrder, false));
    return (v >> o.bit) & 1u;
}
const StageProfile& StageSimulator::profile() const { return m_impl->profile; }

}  // namespace qs::hw
