// core/ros/inline_callback_queue.hpp - a roscpp callback queue that runs each callback at once,
// on the thread that hands it over.
//
// roscpp's network thread reads a message and adds its callback to a queue; with the global
// queue a spinner thread must then wake up to run it: one thread hand-off (a wake-up from idle,
// tens to hundreds of microseconds) per message. A subscription given this queue instead
// (ros::SubscribeOptions::callback_queue) runs its callback on the network thread itself, right
// after the message is read. The callback must therefore be short and must not block: the
// network thread also reads every other subscription and writes every publication of the
// process. rave_ros_node only decodes and queues a cloud there (estimator_node.hpp);
// rave_ros_latency only takes the time of arrival there.
//
// The subscription's own queue never holds more than the message being handed over, so its
// size does not matter. A subscriber using this queue must be shut down before the queue and
// whatever its callback touches are destroyed (roscpp waits for a running callback then).
#pragma once

#include <ros/callback_queue_interface.h>

#include <thread>

namespace rave::ros_node {

class InlineCallbackQueue : public ros::CallbackQueueInterface {
 public:
  void addCallback(const ros::CallbackInterfacePtr& callback, uint64_t /*owner_id*/) override {
    // TryAgain only while another thread runs the same subscription's callback (roscpp
    // serialises one subscription's callbacks): wait for it, the message must not be lost.
    while (callback->call() == ros::CallbackInterface::TryAgain) std::this_thread::yield();
  }
  void removeByID(uint64_t /*owner_id*/) override {}  // nothing is ever held
};

}  // namespace rave::ros_node
