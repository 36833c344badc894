#pragma once

/// Forward declarations of the actor runtime's types, for headers that name them without using
/// them (a member `Address<P>`, a `Runtime&` parameter).

namespace mrs::actors {

class Runtime;
class DeterministicRuntime;
class ThreadPoolRuntime;
class ActorBase;
class ActorRef;
class CellBase;
template <typename P>
class Address;
template <typename R>
class Promise;
template <typename P>
class Actor;
template <typename P>
class ProtocolCell;

}  // namespace mrs::actors
