// The controller thread of ScanSession: executes the plan on the stage and the sensors.

#include "core/common/Error.h"
#include "core/device/StageError.h"
#include "core/session/PositionInterpolation.h"
#include "core/session/ScanSessionImpl.h"

#include <algorithm>
#include <cmath>
#include <deque>

namespace qs {

namespace {
using Clock = std::chrono::steady_clock;

Clock::time_point deadlineIn(double seconds) {
    return Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
}
}  // namespace

void ScanSession::Impl::runController(std::vector<int> passes) {
    try {
        setState(SessionState::Connecting, "checking devices");
        withRecovery("connect", [&] {
            const StageStatus st = devices.stage->status();
            if (!st.connected)
                throw DeviceError("stage: not connected" + (st.commError.empty() ? std::string() : " (" + st.commError + ")"));
        });
        for (std::size_t i = 0; i < devices.sensors.size(); ++i) {
            try {
                // A deeper frame queue rides out short starvation of this thread (a frame that
                // does not fit is dropped and its capture missed); only while stopped.
                if (params.sensorQueueCapacity > 0 && !devices.sensors[i]->isRunning() &&
                    devices.sensors[i]->queueCapacity() < params.sensorQueueCapacity)
                    devices.sensors[i]->setQueueCapacity(params.sensorQueueCapacity);
                devices.sensors[i]->start();
            } catch (const std::exception& e) {
                throw DeviceError("sensor " + std::to_string(i) + " (" + devices.sensors[i]->name() + "): " + e.what());
            }
        }
        if (params.homeOnStart) homeAll();
        setState(SessionState::Scanning, "scan started");
        for (int pass : passes) scanPass(pass);
        setLaser(false);
        for (auto& s : devices.sensors) s->stop();
        // Drain the pipeline so every line is meshed before the results are written.
        stopPipeline();
        if (!journalError.empty()) throw FormatError(params.outputDir + "/journal.qscan", "", journalError);
        publishSnapshot(true);
        if (params.writeResults) writeResults(SessionState::Completed, "all passes scanned");
        setState(SessionState::Completed, "all passes scanned");
    } catch (const StopRequested& s) {
        endEarly(s.state, s.reason);
    } catch (const std::exception& e) {
        endEarly(SessionState::Faulted, e.what());
    }
    notifyProgress();
    {
        std::lock_guard<std::mutex> lock(stateMutex);
        controllerRunning = false;
    }
    stateCv.notify_all();
}

void ScanSession::Impl::endEarly(SessionState state, const std::string& reason) {
    // After an emergency stop the axes are already halted; anything else gets a decelerating stop.
    try {
        if (!estop) devices.stage->stop();
    } catch (...) {
        // The scan ends all the same; the device error shows in the stage status.
    }
    setLaser(false);
    for (auto& s : devices.sensors) s->stop();
    stopPipeline();
    publishSnapshot(true);
    try {
        if (params.writeResults) writeResults(state, reason);
    } catch (...) {
        // Results of an unfinished scan are best effort; the journal holds every line.
    }
    setState(state, reason);
}

void ScanSession::Impl::homeAll() {
    setState(SessionState::Homing, "homing all axes");
    withRecovery("home", [&] {
        devices.stage->home();
        if (!devices.stage->waitInPosition(deadlineIn(params.homingTimeoutS)))
            throw DeviceError("stage: homing did not finish within " + std::to_string(params.homingTimeoutS) + " s");
    });
}

void ScanSession::Impl::setLaser(bool on) {
    if (devices.laserOutput.empty()) return;
    try {
        const auto names = devices.stage->outputNames();
        if (std::find(names.begin(), names.end(), devices.laserOutput) == names.end()) return;
        devices.stage->setOutput(devices.laserOutput, on);
    } catch (const std::exception&) {
        // Switching the laser is not worth failing a scan for; the sensors still deliver or not.
    }
}

void ScanSession::Impl::scanPass(int pass) {
    const PassPlan& p = plan.passes[std::size_t(pass)];
    int attempt;
    {
        std::lock_guard<std::mutex> lock(recMutex);
        attempt = attemptOfPass[pass];
    }
    currentPass = pass;
    capturesInPass = 0;
    for (int s : p.sensors) declareMesh(meshIdOf(attempt, pass, s), s);
    checkpoint();
    // Rotation and fixed axes first, then the sweep (paper section 3).
    std::vector<AxisTarget> pose;
    for (const auto& a : devices.stage->axes())
        if (a.name == devices.rotaryAxis) pose.push_back({devices.rotaryAxis, p.rotationDeg});
    for (const auto& [axis, pos] : p.fixedAxesMm) pose.push_back({axis, pos});
    if (!pose.empty()) moveAndSettle(pose, {});
    setLaser(p.laser.enabled);
    if (p.mode == SweepMode::StepAndShoot) scanStepAndShoot(pass, attempt);
    else scanContinuous(pass, attempt);
    for (int s : p.sensors) {
        PipelineItem end;
        end.kind = PipelineItem::Kind::EndOfPass;
        end.meshId = meshIdOf(attempt, pass, s);
        end.sensor = s;
        journalQueue.push(std::move(end));
    }
    std::lock_guard<std::mutex> lock(recMutex);
    passesComplete.insert(pass);
}

void ScanSession::Impl::scanStepAndShoot(int pass, int attempt) {
    const PassPlan& p = plan.passes[std::size_t(pass)];
    const int n = p.captureCount();
    for (int i = 0; i < n; ++i) {
        bool all = true;
        for (int s : p.sensors) all = all && isRecorded(meshIdOf(attempt, pass, s), i);
        if (all) {
            capturesInPass = std::size_t(i + 1);
            continue;
        }
        checkpoint();
        withRecovery("capture " + std::to_string(i) + " of pass " + std::to_string(pass), [&] {
            moveAndSettle({{p.sweepAxis, p.capturePositionMm(i)}}, {});
            const double settledS = steadyNowS();
            const StagePose pose = currentPose();
            for (int s : p.sensors) {
                const int meshId = meshIdOf(attempt, pass, s);
                if (isRecorded(meshId, i)) continue;
                LineProfile prof = captureAfter(s, settledS);
                std::shared_ptr<Scanline> line = scanlinePool->acquire();
                toScanlineInto(prof, geometry[std::size_t(s)], devices.kinematics, pose, *line);
                line->id = i;
                line->sensorId = std::uint32_t(s);
                record(meshId, i, std::move(line));
            }
        });
        capturesInPass = std::size_t(i + 1);
    }
}

void ScanSession::Impl::scanContinuous(int pass, int attempt) {
    const PassPlan& p = plan.passes[std::size_t(pass)];
    const int n = p.captureCount();
    const double dir = p.endMm >= p.startMm ? 1.0 : -1.0;
    const std::size_t axis = devices.stage->axisIndex(p.sweepAxis);
    for (int restarts = 0;; ++restarts) {
        // First capture index not recorded for some sensor: the sweep (re)starts there.
        int first = n;
        for (int s : p.sensors) {
            const int meshId = meshIdOf(attempt, pass, s);
            for (int i = 0; i < n; ++i)
                if (!isRecorded(meshId, i)) {
                    first = std::min(first, i);
                    break;
                }
        }
        if (first >= n) return;
        if (restarts > params.maxRecoveryAttempts)
            throw DeviceError("pass " + std::to_string(pass) + ": continuous sweep failed " + std::to_string(restarts) + " times");
        checkpoint();
        try {
            // Run-up of one capture spacing so the axis is at speed when capture `first` comes.
            const double runUp = p.captureSpacingMm;
            moveAndSettle({{p.sweepAxis, p.capturePositionMm(first) - dir * runUp}}, {});
            std::deque<StagePositionSample> history;
            devices.stage->positionStream().clear();
            for (auto& s : devices.sensors) while (s->tryPopProfile()) {}
            MoveParams mp;
            mp.speed = p.velocityMmS;
            devices.stage->moveAbsolute({{p.sweepAxis, p.endMm + dir * runUp}}, mp);
            std::vector<int> next(p.sensors.size(), first);  // next capture index per sensor
            std::vector<std::deque<LineProfile>> pending(p.sensors.size());
            const auto deadline = deadlineIn(std::fabs(p.endMm - p.startMm) / p.velocityMmS * 3.0 + params.settleTimeoutS);
            bool done = false;
            bool paused = false;
            while (!done) {
                {
                    // A pause mid-sweep stops the axis; the sweep restarts at the first capture
                    // not yet recorded once the operator resumes (nothing is skipped).
                    std::lock_guard<std::mutex> lock(stateMutex);
                    paused = pauseRequested && !stopRequest;
                }
                if (paused) break;
                checkpoint();
                if (Clock::now() > deadline) throw DeviceError("stage: continuous sweep did not reach its end in time");
                for (auto& smp : devices.stage->positionStream().drain()) {
                    // A sample whose poll took long (the poll thread was starved) has an uncertain
                    // sampling instant: better no sample there than a wrong one.
                    if (smp.roundTripS > params.maxPoseSampleRoundTripS) {
                        ++uncertainStageSamples;
                        continue;
                    }
                    history.push_back(std::move(smp));
                }
                while (history.size() > 8192) history.pop_front();
                done = true;
                PositionInterpolationParams ip;
                ip.maxSampleGapS = params.maxPoseSampleGapS;
                // Collect every profile queued now (the sensors may run faster than this loop);
                // when none is queued, wait for the first sensor's next frame (no busy loop).
                bool gotAny = false;
                for (std::size_t k = 0; k < p.sensors.size(); ++k)
                    while (auto prof = devices.sensors[std::size_t(p.sensors[k])]->tryPopProfile()) {
                        pending[k].push_back(std::move(*prof));
                        gotAny = true;
                    }
                if (!gotAny)
                    if (auto prof = devices.sensors[std::size_t(p.sensors.front())]->waitProfile(0.02))
                        pending.front().push_back(std::move(*prof));
                const double newestSampleS = history.empty() ? -1.0 : steadySeconds(history.back());
                for (std::size_t k = 0; k < p.sensors.size(); ++k) {
                    const int s = p.sensors[k];
                    const int meshId = meshIdOf(attempt, pass, s);
                    // A frame is placed once a stage sample at or after its exposure has arrived,
                    // so its pose is interpolated, never extrapolated. A frame in a hole of the
                    // stream waits until the velocity after the hole is known (two baselines of
                    // samples), so the hole can be judged for bridging.
                    while (!pending[k].empty() && pending[k].front().timestampS <= newestSampleS) {
                        const double frameS = pending[k].front().timestampS;
                        const PositionInterpolationResult at = interpolatePositions(history, frameS, ip);
                        if (at.status == PositionInterpolationStatus::SampleGap &&
                            newestSampleS - frameS < 2.0 * ip.velocityBaselineS)
                            break;
                        const LineProfile prof = std::move(pending[k].front());
                        pending[k].pop_front();
                        if (!at.ok()) {
                            // No samples around the exposure: the frame is not used (its capture
                            // gets another frame or becomes an empty row), and it is counted.
                            ++unposedFrames;
                            continue;
                        }
                        const std::vector<double>& pos = at.positions;
                        const double f = (pos[axis] - p.startMm) * dir / p.captureSpacingMm;
                        const StagePose pose = poseFromPositions(pos);
                        // Captures passed without a frame become empty rows (counted, not silent).
                        while (next[k] < n && f > next[k] + 0.5) {
                            if (!isRecorded(meshId, next[k])) {
                                const Eigen::Isometry3d m2s = devices.kinematics.machineToStage(pose);
                                std::shared_ptr<Scanline> empty = scanlinePool->acquire();
                                empty->id = next[k];
                                empty->sensorId = std::uint32_t(s);
                                empty->stagePose = pose;
                                empty->laserOrigin = m2s * geometry[std::size_t(s)].laserOrigin;
                                empty->fanDirection = (m2s.linear() * geometry[std::size_t(s)].fanDirection).normalized();
                                empty->planeNormal = (m2s.linear() * geometry[std::size_t(s)].planeNormal).normalized();
                                record(meshId, next[k], std::move(empty));
                                ++missedCaptures;
                            }
                            ++next[k];
                        }
                        if (next[k] < n && std::fabs(f - next[k]) <= 0.5) {
                            if (!isRecorded(meshId, next[k])) {
                                std::shared_ptr<Scanline> line = scanlinePool->acquire();
                                toScanlineInto(prof, geometry[std::size_t(s)], devices.kinematics, pose, *line);
                                line->id = next[k];
                                line->sensorId = std::uint32_t(s);
                                record(meshId, next[k], std::move(line));
                            }
                            ++next[k];
                        }
                    }
                    if (next[k] < n) done = false;
                }
                capturesInPass = std::size_t(*std::min_element(next.begin(), next.end()));
            }
            if (paused) {
                devices.stage->stop();
                devices.stage->waitInPosition(deadlineIn(params.settleTimeoutS));
                checkpoint();  // blocks while paused
                --restarts;    // a pause is not a failure
                continue;
            }
            if (!devices.stage->waitInPosition(deadlineIn(params.settleTimeoutS)))
                throw DeviceError("stage: axis " + p.sweepAxis + " did not come to rest after the sweep");
            return;
        } catch (const StopRequested&) {
            throw;
        } catch (const InvalidArgument&) {
            throw;
        } catch (const DeviceError& e) {
            recoverStage(e.what());
        }
    }
}

template <typename Op>
void ScanSession::Impl::withRecovery(const std::string& what, Op&& op) {
    for (int attempt = 0;; ++attempt) {
        try {
            op();
            return;
        } catch (const StopRequested&) {
            throw;
        } catch (const DeviceError& e) {
            if (estop) throw StopRequested{SessionState::Aborted, "emergency stop"};
            if (attempt >= params.maxRecoveryAttempts)
                throw DeviceError(what + ": giving up after " + std::to_string(attempt) + " recovery attempt(s): " + e.what());
            recoverStage(what + ": " + e.what());
        }
    }
}

void ScanSession::Impl::recoverStage(const std::string& reason) {
    setState(SessionState::Paused, "fault: " + reason);
    double backoff = params.recoveryBackoffS;
    for (int attempt = 0; attempt <= params.maxRecoveryAttempts; ++attempt) {
        if (!waitFor(backoff)) {
            std::lock_guard<std::mutex> lock(stateMutex);
            throw stopRequest.value_or(StopRequested{SessionState::Aborted, "stopped during recovery"});
        }
        backoff = std::min(2.0, backoff * 2.0);
        try {
            StageStatus st = devices.stage->status();
            if (!st.connected) continue;  // the driver reconnects on its own thread
            bool alarm = false, stalled = false;
            for (const auto& a : st.axes) {
                alarm = alarm || a.alarm;
                stalled = stalled || a.stalled;
            }
            // A stalled axis still "moves": end that move before anything else.
            if (stalled) devices.stage->stop();
            if (alarm || stalled) devices.stage->resetAlarm();
            // Wait for a fresh status read after the reset, then decide on re-homing.
            if (!devices.stage->waitInPosition(deadlineIn(params.settleTimeoutS))) continue;
            st = devices.stage->status();
            bool lost = false;
            for (const auto& a : st.axes) lost = lost || !a.homed;
            if (lost && params.homeOnStart) {
                setState(SessionState::Homing, "re-homing: the stage lost its position");
                devices.stage->home();
                if (!devices.stage->waitInPosition(deadlineIn(params.homingTimeoutS))) continue;
            }
            ++recoveries;
            setState(SessionState::Scanning, "recovered from: " + reason);
            return;
        } catch (const DeviceError&) {
            continue;  // still failing: back off and try again
        }
    }
    throw DeviceError("recovery failed: " + reason);
}

void ScanSession::Impl::moveAndSettle(const std::vector<AxisTarget>& targets, const MoveParams& move) {
    try {
        devices.stage->moveAbsolute(targets, move);
    } catch (const MoveOutcomeUnknownError&) {
        // The driver re-read the state and did not re-send. An absolute move is idempotent, so
        // commanding the same target again cannot move the part twice.
        devices.stage->moveAbsolute(targets, move);
    }
    if (!devices.stage->waitInPosition(deadlineIn(params.settleTimeoutS)))
        throw DeviceError("stage: not in position " + std::to_string(params.settleTimeoutS) + " s after a move to " +
                          targets.front().axis + " = " + std::to_string(targets.front().position));
}

StagePose ScanSession::Impl::poseFromPositions(const std::vector<double>& positions) const {
    StagePose pose;
    const auto& axes = devices.stage->axes();
    for (std::size_t i = 0; i < axes.size() && i < positions.size(); ++i) {
        if (axes[i].name == devices.xAxis) pose.xMm = positions[i];
        else if (axes[i].name == devices.yAxis) pose.yMm = positions[i];
        else if (axes[i].name == devices.rotaryAxis) pose.aDeg = positions[i];
    }
    return pose;
}

StagePose ScanSession::Impl::currentPose() const {
    const StageStatus st = devices.stage->status();
    std::vector<double> pos;
    for (const auto& a : st.axes) pos.push_back(a.position);
    return poseFromPositions(pos);
}

LineProfile ScanSession::Impl::captureAfter(int sensor, double notBeforeS) {
    LineSensor& s = *devices.sensors[std::size_t(sensor)];
    const auto deadline = deadlineIn(params.captureTimeoutS);
    while (Clock::now() < deadline) {
        if (estop) throw StopRequested{SessionState::Aborted, "emergency stop"};
        const double left = std::chrono::duration<double>(deadline - Clock::now()).count();
        auto prof = s.waitProfile(std::max(0.001, std::min(left, 0.1)));
        if (prof && prof->timestampS >= notBeforeS) return std::move(*prof);
        if (!prof && !s.isRunning())
            throw DeviceError("sensor " + std::to_string(sensor) + " (" + s.name() + ") stopped: " + s.status().message);
    }
    throw DeviceError("sensor " + std::to_string(sensor) + " (" + s.name() + "): no profile within " +
                      std::to_string(params.captureTimeoutS) + " s after the stage settled");
}

bool ScanSession::Impl::isRecorded(int meshId, std::int64_t captureIndex) const {
    std::lock_guard<std::mutex> lock(recMutex);
    auto it = recorded.find(meshId);
    return it != recorded.end() && it->second.count(captureIndex) != 0;
}

void ScanSession::Impl::record(int meshId, std::int64_t captureIndex, std::shared_ptr<const Scanline> line) {
    {
        std::lock_guard<std::mutex> lock(recMutex);
        if (!recorded[meshId].insert(captureIndex).second) return;  // never twice
    }
    PipelineItem item;
    item.kind = PipelineItem::Kind::Line;
    item.meshId = meshId;
    item.sensor = sensorOfMesh(meshId);
    item.line = std::move(line);
    if (!journalQueue.push(std::move(item))) throw Error("scan pipeline closed while recording");
}

}  // namespace qs
