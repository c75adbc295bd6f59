#include "device_callbacks.hpp"

#include <boost/make_shared.hpp>

namespace emu {
namespace {

class IsolatedCallback final : public ros::CallbackInterface {
 public:
  IsolatedCallback(ros::CallbackInterfacePtr inner, DeviceContext& device)
      : inner_(std::move(inner)), device_(device) {}
  CallResult call() override {
    if (device_.faulted()) return Success;  // dropped, as its hooks are no longer called
    try {
      return inner_->call();
    } catch (const std::exception& e) {
      device_.fault("ros_callback", e.what());
    } catch (...) {
      device_.fault("ros_callback", "a non-standard exception");
    }
    return Success;
  }
  bool ready() override { return inner_->ready(); }

 private:
  ros::CallbackInterfacePtr inner_;
  DeviceContext& device_;
};

}  // namespace

void DeviceCallbacks::addCallback(const ros::CallbackInterfacePtr& callback, uint64_t owner_id) {
  shared_.addCallback(boost::make_shared<IsolatedCallback>(callback, device_), owner_id);
}

}  // namespace emu
