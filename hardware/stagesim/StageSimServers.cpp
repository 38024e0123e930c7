// StageSimulator: Modbus TCP (thread per connection) and RTU (frames on a file descriptor) server loops.
#include "hardware/stagesim/StageSimulatorImpl.h"

#include <arpa/inet.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>
#include <cerrno>
#include <cstring>

namespace qs::hw {

using Clock = StageSimulator::Clock;
using namespace simdetail;

namespace {

std::uint16_t crc16(const std::uint8_t* p, std::size_t n) {
    std::uint16_t crc = 0xFFFF;
    for (std::size_t i = 0; i < n; ++i) {
        crc ^= p[i];
        for (int k = 0; k < 8; ++k) crc = (crc & 1) ? std::uint16_t((crc >> 1) ^ 0xA001) : std::uint16_t(crc >> 1);
    }
    return crc;
}

}  // namespace

void StageSimulator::Impl::clientLoop(int fd, const std::shared_ptr<std::atomic<bool>>& done) {
    modbus_t* ctx = modbus_new_tcp("127.0.0.1", 502);
    if (ctx) {
        modbus_set_socket(ctx, fd);
        std::uint8_t q[MODBUS_TCP_MAX_ADU_LENGTH];
        while (!stopping) {
            const int rc = modbus_receive(ctx, q);
            if (rc == -1) break;
            if (rc == 0) continue;
            if (handle(ctx, q, rc, modbus_get_header_length(ctx), false) == Outcome::Close) break;
        }
        modbus_set_socket(ctx, -1);
        modbus_free(ctx);
    }
    {
        std::lock_guard<std::mutex> lock(clientsMutex);
        clientFds.erase(fd);
    }
    ::close(fd);
    done->store(true);
}

void StageSimulator::Impl::acceptLoop() {
    for (;;) {
        const int c = ::accept(listenFd, nullptr, nullptr);
        if (stopping) {
            if (c >= 0) ::close(c);
            break;
        }
        if (c < 0) {
            if (errno == EINTR || errno == ECONNABORTED) continue;
            break;
        }
        std::lock_guard<std::mutex> lock(clientsMutex);
        {
            std::lock_guard<std::mutex> s(mutex);
            ++connectionCount;
        }
        // Reap finished connections so a long run with many reconnects does not pile up threads.
        for (auto it = clientThreads.begin(); it != clientThreads.end();) {
            if (it->done->load()) {
                it->thread.join();
                it = clientThreads.erase(it);
            } else {
                ++it;
            }
        }
        clientFds.insert(c);
        auto done = std::make_shared<std::atomic<bool>>(false);
        clientThreads.push_back({std::thread([this, c, done] { clientLoop(c, done); }), done});
    }
}

void StageSimulator::Impl::rtuLoop(int fd) {
    modbus_t* ctx = modbus_new_rtu("/dev/null", 115200, 'N', 8, 1);
    if (!ctx) return;
    modbus_set_socket(ctx, fd);
    std::vector<std::uint8_t> buf;
    std::uint8_t tmp[512];
    while (!stopping) {
        pollfd p{fd, POLLIN, 0};
        const int pr = ::poll(&p, 1, 20);
        if (pr < 0 && errno != EINTR) break;
        if (pr <= 0) continue;
        if (p.revents & (POLLERR | POLLNVAL)) break;
        if (!(p.revents & POLLIN)) {
            // POLLHUP without data: the client side closed the tty; wait for it to reopen.
            std::unique_lock<std::mutex> lock(mutex);
            stopCv.wait_for(lock, std::chrono::milliseconds(5), [&] { return stopping.load(); });
            continue;
        }
        const ssize_t n = ::read(fd, tmp, sizeof tmp);
        if (n <= 0) continue;
        buf.insert(buf.end(), tmp, tmp + n);
        for (;;) {
            if (buf.size() < 2) break;
            const int fc = buf[1];
            std::size_t need = 0;
            if (fc >= 1 && fc <= 6) need = 8;
            else if (fc == 15 || fc == 16) {
                if (buf.size() < 7) break;
                need = 9 + std::size_t(buf[6]);
            } else {
                buf.clear();  // unknown function: resynchronise on the next frame
                break;
            }
            if (buf.size() < need) break;
            std::vector<std::uint8_t> frame(buf.begin(), buf.begin() + std::ptrdiff_t(need));
            buf.erase(buf.begin(), buf.begin() + std::ptrdiff_t(need));
            const std::uint16_t crc = crc16(frame.data(), need - 2);
            if (frame[need - 2] != (crc & 0xFF) || frame[need - 1] != (crc >> 8)) {
                buf.clear();
                break;
            }
            handle(ctx, frame.data(), int(need), 1, true);
        }
    }
    modbus_set_socket(ctx, -1);
    modbus_free(ctx);
}

}  // namespace qs::hw
