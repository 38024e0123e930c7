list(APPEND QS_HARDWARE_SOURCES
  modbus/ModbusError.cpp
  modbus/ModbusLink.cpp
  modbus/ModbusStage.cpp
  modbus/ModbusStageConfig.cpp
  modbus/ModbusStageJog.cpp
  modbus/ModbusStagePoll.cpp
  modbus/ModbusStageThread.cpp
  modbus/StageProfile.cpp
)
