// Objects the world lends to plugins by name, e.g. the arm as "arm" (an arm::ArmInterface):
// the robot's own proprioception and actuators, which an agent plugin drives directly.
// Sensor data does not go through here: plugins get it as messages. Not owned; the objects
// live as long as the Simulation that owns the components providing them.
#pragma once

#include <map>
#include <stdexcept>
#include <string>
#include <typeindex>
#include <utility>

namespace ttsim {

class Services {
 public:
  /// @throws std::logic_error if `name` is already provided.
  template <class T>
  void provide(const std::string& name, T* object) {
    if (!entries_.emplace(name, Entry{std::type_index(typeid(T)), object}).second) {
      throw std::logic_error("Services: \"" + name + "\" is provided twice");
    }
  }

  /// The object provided as `name`, or null if there is none.
  /// @throws std::logic_error if it was provided with another type.
  template <class T>
  T* find(const std::string& name) const {
    const auto it = entries_.find(name);
    if (it == entries_.end()) return nullptr;
    if (it->second.type != std::type_index(typeid(T))) {
      throw std::logic_error("Services: \"" + name + "\" is not a " + typeid(T).name());
    }
    return static_cast<T*>(it->second.object);
  }

 private:
  struct Entry {
    std::type_index type;
    void* object;
  };
  std::map<std::string, Entry> entries_;
};

}  // namespace ttsim
