#pragma once
// Test helper: an INDEPENDENT Modbus TCP server (and RTU on a pseudo-terminal) implementing the
// generic profile's register map from docs/stage.md ("Generic profile: our register map for a
// PLC") alone, on raw POSIX sockets and hand-made framing (MBAP, RTU CRC-16).
// It shares no code with libmodbus, hardware/modbus or hardware/stagesim, so tests against it
// cannot share their misreadings of the protocol or the map. It plays a simple PLC: constant
// speed moves, velocity jogs with the 300 ms keep-alive, stop/home/alarm-reset command bits,
// coils 0/1, all axes behind one unit id. Legal protocol variations are switched on per test:
// responses written byte by byte, delayed responses, exception responses, a wrong transaction
// id, closing the connection, refusing connections, another unit id.

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <pty.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace qs::test {

class IndependentModbusPeer {
public:
    using Clock = std::chrono::steady_clock;

    struct Channel {
        double pos = 0.0;          ///< steps (unwrapped)
        bool moving = false;
        double moveFrom = 0.0, moveTo = 0.0, moveSpeed = 0.0;
        Clock::time_point moveStart{};
        bool jogging = false;
        double jogVelocity = 0.0, jogMin = 0.0, jogMax = 0.0;
        Clock::time_point jogSince{}, jogKeepAlive{};
        bool homed = false;
        std::uint16_t alarm = 0;
        std::uint16_t lastMoveId = 0;
        int movesStarted = 0;
        int jogWrites = 0;
        bool jogTimedOut = false;
        std::int64_t wrapSteps = 0;  ///< > 0: rotary axis wrapping at this many steps
    };

    /// A one-shot exception answer for the next request with this function code whose address
    /// range contains `address` (-1: any address).
    struct ExceptionRule {
        int function = 0;
        int address = -1;
        int code = 0;
        int remaining = 0;
    };

    /// unitId: the one unit id this PLC answers (others get exception 0x0B, as a gateway would).
    /// wrapSteps[c] > 0 makes channel c a wrapping rotary axis.
    explicit IndependentModbusPeer(int unitId = 1, std::vector<std::int64_t> wrapSteps = {0, 0, 36000})
        : m_unitId(unitId) {
        m_channels.resize(wrapSteps.size());
        for (std::size_t c = 0; c < wrapSteps.size(); ++c) m_channels[c].wrapSteps = wrapSteps[c];
        m_listen = ::socket(AF_INET, SOCK_STREAM, 0);
        if (m_listen < 0) throw std::runtime_error("peer: socket() failed");
        int one = 1;
        ::setsockopt(m_listen, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
        sockaddr_in a{};
        a.sin_family = AF_INET;
        a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
        a.sin_port = 0;
        if (::bind(m_listen, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 || ::listen(m_listen, 8) != 0)
            throw std::runtime_error("peer: bind/listen failed");
        socklen_t len = sizeof a;
        ::getsockname(m_listen, reinterpret_cast<sockaddr*>(&a), &len);
        m_port = ntohs(a.sin_port);
        m_thread = std::thread([this] { run(); });
    }
    ~IndependentModbusPeer() {
        stop();
        if (m_rtuThread.joinable()) m_rtuThread.join();
        if (m_ptyMaster >= 0) ::close(m_ptyMaster);
        if (m_ptySlave >= 0) ::close(m_ptySlave);
    }

    /// Also serves Modbus RTU (unit id, PDU, CRC-16 low byte first) on the master side of a
    /// pseudo-terminal; returns the slave tty path for the client ("" if openpty failed).
    /// Requests for other unit ids get no answer, as on a multi-drop line.
    std::string serveRtuOnPty() {
        termios t{};
        cfmakeraw(&t);
        char name[256] = {0};
        if (::openpty(&m_ptyMaster, &m_ptySlave, name, &t, nullptr) != 0) return "";
        m_rtuThread = std::thread([this] { runRtu(); });
        return name;
    }
    IndependentModbusPeer(const IndependentModbusPeer&) = delete;
    IndependentModbusPeer& operator=(const IndependentModbusPeer&) = delete;

    int port() const { return m_port; }

    /// Stops serving: closes the listening socket and every connection (a PLC switched off).
    void stop() {
        m_stop = true;
        if (m_thread.joinable()) m_thread.join();
        if (m_listen >= 0) ::close(m_listen);
        m_listen = -1;
        notify();
    }

    // ---- variations (take effect on the next request) ----
    void setByteByByte(bool on) { m_byteByByte = on; }
    /// Maps only the documented status registers (0x0000-0x0004 + 8c): a read that covers the
    /// unused words 0x0005-0x0007 of a channel gets ILLEGAL DATA ADDRESS, as from a PLC that maps
    /// declared variables only.
    void setStrictMap(bool on) { m_strictMap = on; }
    /// Delays the answer of the next `count` requests with function code fc (0: any) by `ms`;
    /// the request is executed first.
    void delayNext(int fc, int ms, int count = 1) {
        std::lock_guard<std::mutex> l(m_mutex);
        m_delay = {fc, ms, count};
    }
    void exceptionNext(int function, int address, int code, int count = 1) {
        std::lock_guard<std::mutex> l(m_mutex);
        m_exception = {function, address, code, count};
    }
    /// The answer to the next request with function code fc (0: any) carries transaction id + 1
    /// (the request is executed).
    void wrongTransactionIdNext(int fc) {
        std::lock_guard<std::mutex> l(m_mutex);
        m_wrongTid = {fc, 0, 1};
    }
    /// The next request with function code fc (0: any) after `skip` such requests is executed,
    /// then the connection closes without an answer (the peer keeps accepting new connections
    /// unless refuseConnections(true)).
    void closeOnNext(int fc, int skip = 0) {
        std::lock_guard<std::mutex> l(m_mutex);
        m_close = {fc, skip, 1};
    }
    /// Once `n` more moves have started, the peer answers that move and then goes away for good
    /// (refuseConnections(true)): a PLC switched off mid-scan, triggered by the peer itself.
    void goneAfterMoves(int n) {
        std::lock_guard<std::mutex> l(m_mutex);
        m_goneAfterMoves = n;
    }
    /// Refused connections are accepted and closed at once; an open connection is closed too.
    void refuseConnections(bool on) {
        m_refuse = on;
        if (on) m_dropNow = true;
    }

    // ---- observation ----
    std::int64_t positionSteps(std::size_t c) {
        std::lock_guard<std::mutex> l(m_mutex);
        update(Clock::now());
        return reported(m_channels[c]);
    }
    Channel channel(std::size_t c) {
        std::lock_guard<std::mutex> l(m_mutex);
        update(Clock::now());
        return m_channels[c];
    }
    std::uint64_t requests() {
        std::lock_guard<std::mutex> l(m_mutex);
        return m_requests;
    }
    std::uint64_t connections() {
        std::lock_guard<std::mutex> l(m_mutex);
        return m_connections;
    }
    bool coil(int address) {
        std::lock_guard<std::mutex> l(m_mutex);
        return address >= 0 && address < 2 && m_coils[address];
    }
    /// Waits (condition variable, notified on every request and connection) until pred holds.
    bool waitUntil(const std::function<bool()>& pred, double timeoutS) {
        std::unique_lock<std::mutex> l(m_eventMutex);
        const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timeoutS));
        for (;;) {
            const std::uint64_t seen = m_events;  // an event during pred() is not missed
            l.unlock();
            const bool ok = pred();
            l.lock();
            if (ok) return true;
            if (!m_eventCv.wait_until(l, deadline, [&] { return m_events != seen; })) {
                l.unlock();
                return pred();
            }
        }
    }
    /// Channel state under the lock, evaluated at now.
    template <class F>
    void with(F&& f) {
        std::lock_guard<std::mutex> l(m_mutex);
        update(Clock::now());
        f(m_channels);
    }

private:
    static std::int64_t floorMod(std::int64_t a, std::int64_t m) { return ((a % m) + m) % m; }
    static std::int64_t reported(const Channel& ch) {
        const std::int64_t p = std::llround(ch.pos);
        return ch.wrapSteps > 0 ? floorMod(p, ch.wrapSteps) : p;
    }

    void notify() {
        { std::lock_guard<std::mutex> l(m_eventMutex); ++m_events; }
        m_eventCv.notify_all();
    }

    /// Advances every channel to time t (constant-speed moves, jogs with the watchdog).
    void update(Clock::time_point t) {
        for (Channel& ch : m_channels) {
            if (ch.moving) {
                const double dt = std::chrono::duration<double>(t - ch.moveStart).count();
                const double dist = std::abs(ch.moveTo - ch.moveFrom);
                const double d = std::min(dist, ch.moveSpeed * std::max(0.0, dt));
                ch.pos = ch.moveFrom + (ch.moveTo >= ch.moveFrom ? d : -d);
                if (d >= dist) {
                    ch.pos = ch.moveTo;
                    ch.moving = false;
                }
            }
            if (ch.jogging) {
                Clock::time_point end = t;
                const auto watchdog = ch.jogKeepAlive + std::chrono::milliseconds(300);
                bool timedOut = false;
                if (watchdog < end) {
                    end = watchdog;
                    timedOut = true;
                }
                const double dt = std::chrono::duration<double>(end - ch.jogSince).count();
                double p = ch.pos + ch.jogVelocity * std::max(0.0, dt);
                bool atLimit = false;
                if (p >= ch.jogMax && ch.jogVelocity > 0) p = ch.jogMax, atLimit = true;
                if (p <= ch.jogMin && ch.jogVelocity < 0) p = ch.jogMin, atLimit = true;
                ch.pos = p;
                ch.jogSince = end;
                if (timedOut || atLimit) {
                    ch.jogging = false;
                    ch.jogTimedOut = ch.jogTimedOut || timedOut;
                }
            }
        }
    }

    static std::int32_t s32(const std::uint16_t* w) { return std::int32_t(std::uint32_t(w[0]) << 16 | w[1]); }

    std::uint16_t readRegister(int a) {
        const int c = a / 8, off = a % 8;
        if (c >= int(m_channels.size())) return 0;
        const Channel& ch = m_channels[std::size_t(c)];
        const std::uint32_t p = std::uint32_t(std::int32_t(reported(ch)));
        switch (off) {
            case 0: return std::uint16_t(p >> 16);
            case 1: return std::uint16_t(p & 0xFFFF);
            case 2: {
                const bool busy = ch.moving || ch.jogging;
                std::uint16_t f = 0;
                if (busy) f |= 1;
                if (!busy && ch.alarm == 0) f |= 2;
                if (ch.homed) f |= 4;
                if (ch.alarm) f |= 32;
                f |= 64;
                return f;
            }
            case 3: return ch.alarm;
            case 4: return ch.lastMoveId;
            default: return 0;
        }
    }

    /// Executes one PDU; returns the response PDU (an exception answer on refusal).
    std::vector<std::uint8_t> execute(const std::vector<std::uint8_t>& pdu) {
        auto ex = [&](int code) { return std::vector<std::uint8_t>{std::uint8_t(pdu[0] | 0x80), std::uint8_t(code)}; };
        if (pdu.empty()) return {0x80, 0x01};
        const int fc = pdu[0];
        auto u16 = [&](std::size_t i) { return int(pdu[i]) << 8 | pdu[i + 1]; };
        int address = pdu.size() >= 3 ? u16(1) : -1;
        if (m_exception.remaining > 0 && m_exception.function == fc) {
            int count = 1;
            if ((fc == 0x03 || fc == 0x10 || fc == 0x01 || fc == 0x0F) && pdu.size() >= 5) count = u16(3);
            if (m_exception.address < 0 || (m_exception.address >= address && m_exception.address < address + count)) {
                --m_exception.remaining;
                return ex(m_exception.code);
            }
        }
        const auto now = Clock::now();
        update(now);
        const int statusEnd = int(m_channels.size()) * 8;
        if (fc == 0x03) {
            if (pdu.size() != 5) return ex(0x03);
            const int count = u16(3);
            if (count < 1 || count > 125) return ex(0x03);
            if (address + count > statusEnd) return ex(0x02);
            if (m_strictMap)
                for (int i = address; i < address + count; ++i)
                    if (i % 8 > 4) return ex(0x02);
            std::vector<std::uint8_t> r{0x03, std::uint8_t(2 * count)};
            for (int i = 0; i < count; ++i) {
                const std::uint16_t v = readRegister(address + i);
                r.push_back(std::uint8_t(v >> 8));
                r.push_back(std::uint8_t(v & 0xFF));
            }
            return r;
        }
        if (fc == 0x10 || fc == 0x06) {
            std::vector<std::uint16_t> w;
            if (fc == 0x06) {
                if (pdu.size() != 5) return ex(0x03);
                w.push_back(std::uint16_t(u16(3)));
            } else {
                if (pdu.size() < 6) return ex(0x03);
                const int count = u16(3);
                if (count < 1 || count > 123 || pdu[5] != 2 * count || pdu.size() != std::size_t(6 + 2 * count)) return ex(0x03);
                for (int i = 0; i < count; ++i) w.push_back(std::uint16_t(u16(6 + 2 * i)));
            }
            if (!writeRegisters(address, w, now)) return ex(0x02);
            if (fc == 0x06) return pdu;
            return {0x10, pdu[1], pdu[2], pdu[3], pdu[4]};
        }
        if (fc == 0x05) {
            if (pdu.size() != 5) return ex(0x03);
            const int v = u16(3);
            if (v != 0xFF00 && v != 0x0000) return ex(0x03);
            if (address < 0 || address > 1) return ex(0x02);
            m_coils[address] = v == 0xFF00;
            return pdu;
        }
        if (fc == 0x01) {
            if (pdu.size() != 5) return ex(0x03);
            const int count = u16(3);
            if (count < 1 || address + count > 2) return ex(0x02);
            std::uint8_t bits = 0;
            for (int i = 0; i < count; ++i)
                if (m_coils[address + i]) bits |= std::uint8_t(1u << i);
            return {0x01, 1, bits};
        }
        return ex(0x01);
    }

    bool writeRegisters(int a, const std::vector<std::uint16_t>& w, Clock::time_point now) {
        const int n = int(m_channels.size());
        const int count = int(w.size());
        // Move block 0x0100 + 16c, 10 words, started by a non-zero move id (word 9).
        if (a >= 0x0100 && a < 0x0100 + 16 * n && (a - 0x0100) % 16 == 0 && count == 10) {
            Channel& ch = m_channels[std::size_t((a - 0x0100) / 16)];
            const std::uint16_t type = w[0];
            const std::int32_t position = s32(&w[1]);
            const std::int32_t speed = s32(&w[3]);
            const std::uint16_t id = w[9];
            if (id == 0) return true;  // block stored, not started
            if (ch.alarm) return true;  // a drive in alarm ignores moves
            double target = 0.0;
            const double here = ch.pos;
            if (type == 1) {
                target = position;
            } else if (type == 2) {
                target = (ch.moving ? ch.moveTo : here) + position;
            } else if ((type == 9 || type == 10 || type == 11) && ch.wrapSteps > 0) {
                const std::int64_t rev = ch.wrapSteps;
                const std::int64_t cur = floorMod(std::llround(here), rev);
                std::int64_t d = floorMod(std::int64_t(position) - cur, rev);  // [0, rev)
                if (type == 9 && d > rev / 2) d -= rev;
                if (type == 11 && d > 0) d -= rev;
                target = here + double(d);
            } else {
                ch.alarm = 3;  // invalid move data
                return true;
            }
            if (speed <= 0) {
                ch.alarm = 3;
                return true;
            }
            ch.jogging = false;
            ch.moving = true;
            ch.moveFrom = here;
            ch.moveTo = target;
            ch.moveSpeed = speed;
            ch.moveStart = now;
            ch.lastMoveId = id;
            ++ch.movesStarted;
            if (m_goneAfterMoves > 0 && --m_goneAfterMoves == 0) m_refuse = m_dropNow = true;
            if (target == here) ch.moving = false;
            return true;
        }
        // Command register 0x0200 + c: bit 1 stop, 2 emergency stop, 3 home, 4 alarm reset.
        if (a >= 0x0200 && a + count <= 0x0200 + n) {
            for (int i = 0; i < count; ++i) {
                Channel& ch = m_channels[std::size_t(a - 0x0200 + i)];
                const std::uint16_t v = w[std::size_t(i)];
                if (v & (2 | 4)) ch.moving = ch.jogging = false;
                if (v & 8) {
                    ch.moving = ch.jogging = false;
                    ch.pos = 0.0;
                    ch.homed = true;
                }
                if (v & 16) ch.alarm = 0;
            }
            return true;
        }
        // Jog block 0x0300 + 16c, 11 words, started / kept alive by a non-zero jog id (word 10).
        if (a >= 0x0300 && a < 0x0300 + 16 * n && (a - 0x0300) % 16 == 0 && count == 11) {
            Channel& ch = m_channels[std::size_t((a - 0x0300) / 16)];
            if (w[10] == 0) return true;
            ++ch.jogWrites;
            ch.moving = false;
            ch.jogging = true;
            ch.jogVelocity = s32(&w[0]);
            ch.jogMin = s32(&w[6]);
            ch.jogMax = s32(&w[8]);
            ch.jogSince = now;
            ch.jogKeepAlive = now;
            return true;
        }
        return false;
    }

    static bool sendAll(int fd, const std::uint8_t* p, std::size_t n) {
        while (n > 0) {
            const ssize_t k = ::send(fd, p, n, MSG_NOSIGNAL);
            if (k <= 0) return false;
            p += k;
            n -= std::size_t(k);
        }
        return true;
    }

    /// Reads exactly n bytes unless stopped or the connection ends.
    bool readExact(int fd, std::uint8_t* p, std::size_t n) {
        while (n > 0) {
            pollfd pf{fd, POLLIN, 0};
            const int r = ::poll(&pf, 1, 20);
            if (m_stop || m_dropNow) return false;
            if (r <= 0) continue;
            const ssize_t k = ::recv(fd, p, n, 0);
            if (k <= 0) return false;
            p += k;
            n -= std::size_t(k);
        }
        return true;
    }

    void serve(int fd) {
        int one = 1;
        ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
        for (;;) {
            std::uint8_t mbap[7];
            if (!readExact(fd, mbap, 7)) return;
            const int tid = mbap[0] << 8 | mbap[1];
            const int pid = mbap[2] << 8 | mbap[3];
            const int len = mbap[4] << 8 | mbap[5];
            const int uid = mbap[6];
            if (pid != 0 || len < 2 || len > 254) return;  // not Modbus: drop the connection
            std::vector<std::uint8_t> pdu(std::size_t(len - 1));
            if (!readExact(fd, pdu.data(), pdu.size())) return;
            std::vector<std::uint8_t> resp;
            int delayMs = 0;
            bool wrongTid = false, closeNow = false;
            {
                std::lock_guard<std::mutex> l(m_mutex);
                ++m_requests;
                if (uid != m_unitId) resp = {std::uint8_t(pdu[0] | 0x80), 0x0B};
                else resp = execute(pdu);
                const int fc = pdu[0];
                if (m_delay.matches(fc)) {
                    delayMs = m_delay.value;
                    --m_delay.remaining;
                }
                if (m_wrongTid.matches(fc)) {
                    wrongTid = true;
                    --m_wrongTid.remaining;
                }
                if (m_close.matches(fc)) {
                    if (m_close.value > 0) {
                        --m_close.value;
                    } else {
                        closeNow = true;
                        --m_close.remaining;
                    }
                }
            }
            notify();
            if (delayMs > 0) {
                // The PLC is slow to answer (simulated device behaviour, not test synchronisation).
                const auto until = Clock::now() + std::chrono::milliseconds(delayMs);
                while (Clock::now() < until && !m_stop && !m_dropNow)
                    std::this_thread::sleep_for(std::chrono::milliseconds(1));
                if (m_stop || m_dropNow) return;
            }
            if (closeNow) return;  // executed, then the connection closes without an answer
            const int rtid = wrongTid ? (tid + 1) & 0xFFFF : tid;
            std::vector<std::uint8_t> out{std::uint8_t(rtid >> 8), std::uint8_t(rtid & 0xFF), 0, 0,
                                          std::uint8_t((resp.size() + 1) >> 8), std::uint8_t((resp.size() + 1) & 0xFF),
                                          std::uint8_t(uid)};
            out.insert(out.end(), resp.begin(), resp.end());
            if (m_byteByByte) {
                for (std::uint8_t b : out) {
                    if (!sendAll(fd, &b, 1)) return;
                    // One TCP segment per byte (TCP_NODELAY); a short gap keeps them apart.
                    std::this_thread::sleep_for(std::chrono::microseconds(300));
                }
            } else if (!sendAll(fd, out.data(), out.size())) {
                return;
            }
        }
    }

    static std::uint16_t crc16(const std::uint8_t* p, std::size_t n) {
        std::uint16_t crc = 0xFFFF;
        for (std::size_t i = 0; i < n; ++i) {
            crc ^= p[i];
            for (int b = 0; b < 8; ++b) crc = (crc & 1) ? std::uint16_t((crc >> 1) ^ 0xA001) : std::uint16_t(crc >> 1);
        }
        return crc;
    }

    /// RTU request length from the bytes so far (0: not known yet).
    static std::size_t rtuRequestLength(const std::vector<std::uint8_t>& b) {
        if (b.size() < 2) return 0;
        switch (b[1]) {
            case 0x01: case 0x02: case 0x03: case 0x04: case 0x05: case 0x06: return 8;
            case 0x0F: case 0x10: return b.size() < 7 ? 0 : std::size_t(9 + b[6]);
            default: return 4;  // unknown function: unit, function, CRC (answered ILLEGAL FUNCTION)
        }
    }

    void runRtu() {
        std::vector<std::uint8_t> buf;
        while (!m_stop) {
            pollfd pf{m_ptyMaster, POLLIN, 0};
            if (::poll(&pf, 1, 20) <= 0) {
                buf.clear();  // a silent interval (> 3.5 characters) ends any partial frame
                continue;
            }
            std::uint8_t tmp[256];
            const ssize_t k = ::read(m_ptyMaster, tmp, sizeof tmp);
            if (k <= 0) continue;
            buf.insert(buf.end(), tmp, tmp + k);
            for (;;) {
                const std::size_t need = rtuRequestLength(buf);
                if (need == 0 || buf.size() < need) break;
                std::vector<std::uint8_t> frame(buf.begin(), buf.begin() + std::ptrdiff_t(need));
                buf.erase(buf.begin(), buf.begin() + std::ptrdiff_t(need));
                const std::uint16_t crc = crc16(frame.data(), need - 2);
                if (frame[need - 2] != (crc & 0xFF) || frame[need - 1] != (crc >> 8)) {
                    buf.clear();  // garbled: resynchronise on the next frame
                    break;
                }
                if (frame[0] != m_unitId) continue;  // another drive's frame
                std::vector<std::uint8_t> resp;
                {
                    std::lock_guard<std::mutex> l(m_mutex);
                    ++m_requests;
                    resp = execute(std::vector<std::uint8_t>(frame.begin() + 1, frame.end() - 2));
                }
                notify();
                std::vector<std::uint8_t> out{std::uint8_t(m_unitId)};
                out.insert(out.end(), resp.begin(), resp.end());
                const std::uint16_t c = crc16(out.data(), out.size());
                out.push_back(std::uint8_t(c & 0xFF));
                out.push_back(std::uint8_t(c >> 8));
                std::size_t off = 0;
                while (off < out.size()) {
                    const ssize_t w = ::write(m_ptyMaster, out.data() + off, out.size() - off);
                    if (w <= 0) break;
                    off += std::size_t(w);
                }
            }
        }
    }

    void run() {
        while (!m_stop) {
            pollfd pf{m_listen, POLLIN, 0};
            if (::poll(&pf, 1, 20) <= 0) continue;
            const int fd = ::accept(m_listen, nullptr, nullptr);
            if (fd < 0) continue;
            {
                std::lock_guard<std::mutex> l(m_mutex);
                ++m_connections;
            }
            notify();
            if (!m_refuse) {
                m_dropNow = false;
                serve(fd);  // one connection at a time, as many small PLCs do
            }
            ::close(fd);
            notify();
        }
    }

    int m_unitId = 1;
    int m_listen = -1;
    int m_port = 0;
    std::thread m_thread;
    std::thread m_rtuThread;
    int m_ptyMaster = -1;
    int m_ptySlave = -1;
    std::atomic<bool> m_stop{false};
    std::atomic<bool> m_byteByByte{false};
    std::atomic<bool> m_strictMap{false};
    std::atomic<bool> m_refuse{false};
    std::atomic<bool> m_dropNow{false};

    std::mutex m_mutex;  // guards everything below
    std::vector<Channel> m_channels;
    bool m_coils[2] = {false, false};
    std::uint64_t m_requests = 0;
    std::uint64_t m_connections = 0;
    struct Rule {
        int function = 0;   ///< 0: any
        int value = 0;      ///< delay ms / requests to skip
        int remaining = 0;
        bool matches(int fc) const { return remaining > 0 && (function == 0 || function == fc); }
    };
    Rule m_delay, m_wrongTid, m_close;
    int m_goneAfterMoves = 0;
    ExceptionRule m_exception;

    std::mutex m_eventMutex;
    std::condition_variable m_eventCv;
    std::uint64_t m_events = 0;
};

}  // namespace qs::test
