#pragma once
/// \file StageProfile.h
/// Device profiles: the Modbus register map of a stage drive as data (resources/devices/*.json),
/// shared by the driver (ModbusStage) and the simulator (StageSimulator). docs/stage.md documents
/// the schema, the shipped profiles and what was verified of the Oriental Motor AZ map.
///
/// Addressing: each axis is bound to a slave (unit id) and a channel. The address of a register
/// for an axis is `address + axisStride * channel`: the AZ profile uses one slave per axis
/// (stride 0), the generic profile one unit with per-channel register blocks.

#include "core/common/Json.h"

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace qs::hw {

enum class WordOrder { HighFirst, LowFirst };

/// A 1- or 2-word register (32-bit values span two registers in the profile's word order).
struct ProfileRegister {
    int address = -1;     ///< of channel 0
    int axisStride = 0;
    int words = 1;        ///< 1 or 2
    int addressFor(int channel) const { return address + axisStride * channel; }
};

/// A register holding flags; bit numbers count from the least significant bit of the (16- or
/// 32-bit) value.
struct ProfileBitRegister : ProfileRegister {
    std::map<std::string, int> bits;
    bool has(const std::string& name) const { return bits.count(name) != 0; }
    int bit(const std::string& name) const { return bits.at(name); }
};

/// A field of the move block: offset in words from the block start.
struct MoveBlockField {
    int offset = 0;
    int words = 1;
    std::optional<std::int64_t> value;   ///< constant fields (data number, current, trigger)
    double scale = 1.0;                  ///< register = physical (steps/s, steps/s^2) * scale
};

struct ProfileOutput {
    enum class Kind { Coil, CommandBit };
    Kind kind = Kind::Coil;
    int address = 0;   ///< coil address (Coil)
    int bit = 0;       ///< bit in the command register (CommandBit)
    int axis = 0;      ///< index of the configured axis whose slave (and channel) carries it
};

/// Optional velocity (jog) mode of a drive: one block per axis, written in one request. A write
/// that covers `jogId` with a non-zero value starts a jog or, re-sent, keeps it alive (a changed
/// velocity ramps to the new one); the drive stops the jog decelerating when no such write came
/// for keepAliveTimeoutS, at the limits (limitMin / limitMax, steps) and on the stop bit of the
/// command register. Fields: velocity (signed steps/s * scale), accel, decel (steps/s^2 * scale),
/// limitMin, limitMax (signed steps), jogId.
struct JogBlock {
    int address = 0;         ///< of channel 0
    int axisStride = 0;
    int length = 0;
    double keepAliveTimeoutS = 0.3;
    std::map<std::string, MoveBlockField> fields;
    int addressFor(int channel) const { return address + axisStride * channel; }
    const MoveBlockField& field(const std::string& name) const { return fields.at(name); }
};

struct StageProfile {
    std::string name;
    std::string description;
    std::string source;                  ///< file it was loaded from
    WordOrder wordOrder = WordOrder::HighFirst;

    /// Move block: written in one "write multiple registers" request per axis; the write that
    /// covers `startField` with a non-zero value starts the move.
    int moveBlockAddress = 0;
    int moveBlockStride = 0;
    int moveBlockLength = 0;
    std::map<std::string, MoveBlockField> moveFields;   ///< type, position, speed, accel, decel, ...
    std::string startField;                             ///< "trigger" (AZ) or "moveId" (generic)
    std::map<std::string, std::int64_t> moveTypes;      ///< absolute, incremental, wrapShortest, ...

    /// Command register (driver input command): start, home, stop, emergencyStop, alarmReset bits.
    ProfileBitRegister command;
    bool commandSelfClearing = false;   ///< false: the driver pulses bits (set, then clear)

    ProfileRegister position;           ///< feedback position, steps (signed)
    ProfileBitRegister flags;           ///< moving, inPosition, homed, ready, alarm, limitPlus, limitMinus
    ProfileRegister alarmCode;
    std::optional<ProfileRegister> lastMoveId;   ///< id of the last started move (optional)

    /// Velocity jog block ("jogBlock"); without it MotionStage::jogVelocity falls back to a move
    /// to the soft limit (JogCapability::velocityMode false).
    std::optional<JogBlock> jog;

    int pollMergeGap = 8;   ///< registers of one slave closer than this are read in one request

    std::map<std::string, ProfileOutput> outputs;
    std::map<std::uint32_t, std::string> alarms;  ///< alarm code -> text

    /// Simulator hints: alarm codes it raises for overtravel, injected alarms and bad data.
    std::uint32_t simOvertravelAlarm = 1;
    std::uint32_t simInjectedAlarm = 2;
    std::uint32_t simDataAlarm = 3;

    const MoveBlockField* field(const std::string& name) const {
        auto it = moveFields.find(name);
        return it == moveFields.end() ? nullptr : &it->second;
    }
    /// "overload" etc., or "unknown alarm 0x.." when the table has no entry.
    std::string alarmText(std::uint32_t code) const;
    /// Highest register address used by channels [0, channels), plus one.
    int registerSpan(int channels) const;
};

/// Parses and validates a profile. Errors are qs::FormatError(source, key path, reason), e.g.
/// ("az.json", "moveBlock.fields.position.offset", "field overlaps \"type\" (words 2..3)").
StageProfile parseStageProfile(const Json& json, const std::string& source);
/// Reads a file (JSON syntax errors name file, line and column) and parses it.
StageProfile loadStageProfile(const std::string& path);

/// Default bus position of the i-th axis: profiles whose registers all have axisStride 0 put
/// each axis on its own slave (1, 2, 3 ...; channel 0), others put all axes on slave 1 with
/// channels 0, 1, 2 ... Returns {slave, channel}.
std::pair<int, int> defaultBinding(const StageProfile& profile, std::size_t axisIndex);

/// 32/16-bit value <-> registers in the given word order.
void encodeWords(std::int64_t value, int words, WordOrder order, std::uint16_t* out);
/// Decodes; `isSigned` sign-extends from 16 or 32 bits.
std::int64_t decodeWords(const std::uint16_t* in, int words, WordOrder order, bool isSigned);

}  // namespace qs::hw
