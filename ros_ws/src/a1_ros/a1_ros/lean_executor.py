"""A single-threaded executor that calls callbacks directly, for nodes with plain-function callbacks.

rclpy's SingleThreadedExecutor pays, for every callback it runs, a Task and a coroutine, a filter over
every entity's callback group and a wait set rebuilt inside an ExitStack that enters each entity,
including one QoS event handler per publisher and subscription. On the A1 stack (20 to 40 messages per
control period in a node) that bookkeeping costs more than taking and handling the messages. This
executor keeps one wait set while the node's entities stay the same, takes everything that is ready after
each wait, and calls subscription, timer, service, client, guard-condition and event callbacks in place.

What it does not do: coroutine callbacks, callback groups (everything runs on the calling thread) and
several nodes with different contexts. Set `A1_EXECUTOR=rclpy` to run the nodes on rclpy's
SingleThreadedExecutor instead (the graph benchmark compares both); `ros_io.make_executor` does so by
itself, with a warning, on an rclpy release other than the one this was tested on (Jazzy's 7.1).
"""

from __future__ import annotations

import contextlib
import threading
import time
from collections.abc import Iterable
from typing import Any

from rclpy.client import Client
from rclpy.context import Context
from rclpy.exceptions import InvalidHandle
from rclpy.executors import ExternalShutdownException
from rclpy.guard_condition import GuardCondition
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.node import Node
from rclpy.service import Service
from rclpy.signals import SignalHandlerGuardCondition
from rclpy.subscription import Subscription
from rclpy.timer import Timer
from rclpy.utilities import get_default_context, timeout_sec_to_nsec
from rclpy.waitable import Waitable


def _run_coroutine(coroutine: Any) -> None:
    """Drive a coroutine that never really suspends (rclpy's event handlers) to its end."""
    try:
        coroutine.send(None)
    except StopIteration:
        return
    coroutine.close()
    raise RuntimeError("LeanExecutor cannot run callbacks that await; use A1_EXECUTOR=rclpy")


class _Entities:
    """One snapshot of the nodes' entities, the wait set sized for them, and pointer lookups."""

    def __init__(self, nodes: Iterable[Node], guards: list[GuardCondition], context: Context) -> None:
        self.subscriptions: list[Subscription] = []
        self.timers: list[Timer] = []
        self.services: list[Service] = []
        self.clients: list[Client] = []
        self.waitables: list[Waitable] = []
        self.guards = list(guards)
        for node in nodes:
            self.subscriptions.extend(node.subscriptions)
            self.timers.extend(node.timers)
            self.services.extend(node.services)
            self.clients.extend(node.clients)
            self.guards.extend(node.guards)
            self.waitables.extend(node.waitables)
        self.key = self.identity(nodes, guards)
        extra = [w.get_num_entities() for w in self.waitables]
        handle = context.handle
        if handle is None:
            raise RuntimeError("LeanExecutor needs an initialised context")
        with handle:
            self.wait_set = _rclpy.WaitSet(
                len(self.subscriptions) + sum(e.num_subscriptions for e in extra),
                len(self.guards) + sum(e.num_guard_conditions for e in extra),
                len(self.timers) + sum(e.num_timers for e in extra),
                len(self.clients) + sum(e.num_clients for e in extra),
                len(self.services) + sum(e.num_services for e in extra),
                sum(e.num_events for e in extra),
                handle,
            )
        self.subscription_of = {s.handle.pointer: s for s in self.subscriptions}
        self.timer_of = {t.handle.pointer: t for t in self.timers}
        self.service_of = {s.handle.pointer: s for s in self.services}
        self.client_of = {c.handle.pointer: c for c in self.clients}
        self.guard_of = {g.handle.pointer: g for g in self.guards}

    @staticmethod
    def identity(nodes: Iterable[Node], guards: list[GuardCondition]) -> tuple:
        """The entities as tuples; comparing two of them is an identity check per element, in C."""
        key: list[tuple] = [tuple(guards)]
        for node in nodes:
            key.append(tuple(node.subscriptions))
            key.append(tuple(node.timers))
            key.append(tuple(node.services))
            key.append(tuple(node.clients))
            key.append(tuple(node.guards))
            key.append(tuple(node.waitables))
        return tuple(key)

    def fill(self, with_waitables: bool) -> None:
        ws = self.wait_set
        ws.clear_entities()
        for sub in self.subscriptions:
            ws.add_subscription(sub.handle)
        for client in self.clients:
            ws.add_client(client.handle)
        for service in self.services:
            ws.add_service(service.handle)
        for timer in self.timers:
            ws.add_timer(timer.handle)
        for guard in self.guards:
            ws.add_guard_condition(guard.handle)
        if with_waitables:
            for waitable in self.waitables:
                waitable.add_to_wait_set(ws)


class LeanExecutor:
    """Runs the callbacks of its nodes on the thread that calls `spin` or `spin_once`.

    The nodes' waitables (in practice the QoS event handlers rclpy makes for every publisher and
    subscription, which report incompatible QoS) join the wait set at most every `event_period` s:
    adding some thirty of them costs more than a whole message, and their events wait until polled.
    """

    event_period = 0.25

    def __init__(self, context: Context | None = None) -> None:
        self._context = get_default_context() if context is None else context
        self._nodes: list[Node] = []
        self._lock = threading.Lock()
        self._wake_guard = GuardCondition(None, None, context=self._context)
        self._sigint_guard = SignalHandlerGuardCondition(self._context)
        self._is_shutdown = False
        self._entities: _Entities | None = None
        self._next_event_poll = 0.0
        self._context.on_shutdown(self.wake)

    @property
    def context(self) -> Context:
        return self._context

    def add_node(self, node: Node) -> bool:
        with self._lock:
            if node in self._nodes:
                return False
            self._nodes.append(node)
        self.wake()
        return True

    def remove_node(self, node: Node) -> None:
        with self._lock:
            if node in self._nodes:
                self._nodes.remove(node)
        self.wake()

    def get_nodes(self) -> list[Node]:
        with self._lock:
            return list(self._nodes)

    def wake(self) -> None:
        with contextlib.suppress(InvalidHandle):
            self._wake_guard.trigger()

    def shutdown(self, timeout_sec: float | None = None) -> bool:
        self._is_shutdown = True
        self.wake()
        return True

    def spin(self) -> None:
        """Run callbacks until `shutdown`; raises ExternalShutdownException when the context shuts down."""
        while self._context.ok() and not self._is_shutdown:
            self.spin_once()

    def spin_once(self, timeout_sec: float | None = None) -> None:
        """Wait until something is ready (or `timeout_sec` passes), then run everything that is ready.

        As with rclpy's executors, returns quietly after `shutdown` and raises ExternalShutdownException
        once the context is shut down.
        """
        if self._is_shutdown:
            return
        if not self._context.ok():
            raise ExternalShutdownException()
        nodes = self.get_nodes()
        guards = [self._wake_guard, self._sigint_guard]
        entities = self._entities
        if entities is None or entities.key != _Entities.identity(nodes, guards):
            entities = self._entities = _Entities(nodes, guards, self._context)
        now = time.monotonic()
        with_waitables = now >= self._next_event_poll
        if with_waitables:
            self._next_event_poll = now + self.event_period
        entities.fill(with_waitables)
        ws = entities.wait_set
        wait_ns = timeout_sec_to_nsec(timeout_sec)
        if not with_waitables:  # an idle node still polls its events on time
            until_poll = max(int((self._next_event_poll - now) * 1e9), 0)
            wait_ns = until_poll if wait_ns < 0 else min(wait_ns, until_poll)
        ws.wait(wait_ns)
        if self._is_shutdown:
            return
        if not self._context.ok():
            raise ExternalShutdownException()
        for pointer in ws.get_ready_entities("guard_condition"):
            guard = entities.guard_of.get(pointer)
            if guard is not None and guard.callback is not None:
                guard.callback()
        for pointer in ws.get_ready_entities("timer"):
            timer = entities.timer_of.get(pointer)
            if timer is not None:
                self._run_timer(timer)
        for pointer in ws.get_ready_entities("subscription"):
            sub = entities.subscription_of.get(pointer)
            if sub is not None:
                self._run_subscription(sub)
        for pointer in ws.get_ready_entities("client"):
            client = entities.client_of.get(pointer)
            if client is not None:
                self._run_client(client)
        for pointer in ws.get_ready_entities("service"):
            service = entities.service_of.get(pointer)
            if service is not None:
                self._run_service(service)
        for waitable in entities.waitables if with_waitables else ():
            try:  # the waitables of an entity a callback above destroyed are gone with it
                if waitable.is_ready(ws):
                    _run_coroutine(waitable.execute(waitable.take_data()))
            except InvalidHandle:
                continue

    # ------------------------------------------------------------------ one entity each
    @staticmethod
    def _run_timer(timer: Any) -> None:
        try:
            with timer.handle:
                if not timer.handle.is_timer_ready():  # a cancelled timer can still wake the wait set
                    return
                timer.handle.call_timer()
        except InvalidHandle:
            return
        timer.callback()

    @staticmethod
    def _run_subscription(sub: Subscription) -> None:
        """Take every message queued on `sub` (not only one), so a burst costs one wait."""
        message_only = sub._callback_type is Subscription.CallbackType.MessageOnly
        while True:
            try:
                with sub.handle:
                    taken = sub.handle.take_message(sub.msg_type, sub.raw)
            except InvalidHandle:
                return
            if taken is None:
                return
            if message_only:
                sub.callback(taken[0])
            else:
                sub.callback(*taken)

    @staticmethod
    def _run_client(client: Any) -> None:
        try:
            with client.handle:
                header, response = client.handle.take_response(client.srv_type.Response)
        except InvalidHandle:
            return
        if header is None:
            return
        try:
            future = client.get_pending_request(header.request_id.sequence_number)
        except KeyError:
            return  # the request was cancelled
        future.set_result(response)

    @staticmethod
    def _run_service(service: Any) -> None:
        try:
            with service.handle:
                request, header = service.handle.service_take_request(service.srv_type.Request)
        except InvalidHandle:
            return
        if header is None:
            return
        response = service.callback(request, service.srv_type.Response())
        service.send_response(response, header)
