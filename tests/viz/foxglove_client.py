"""A small client of the Foxglove WebSocket protocol (ws-protocol spec; subprotocol
``foxglove.sdk.v1``, the only one foxglove-sdk 0.30 accepts, or the older
``foxglove.websocket.v1``), as a browser's Foxglove runs it: it reads the server's JSON
``serverInfo`` and ``advertise`` operations, subscribes to channels by topic and decodes the
binary ``Message Data`` frames (opcode 1: uint32 subscription id, uint64 log time in ns,
then the message payload, little-endian)."""

from __future__ import annotations

import asyncio
import json
import struct

import websockets

SUBPROTOCOLS = ["foxglove.sdk.v1", "foxglove.websocket.v1"]
MESSAGE_DATA = 0x01
_MESSAGE_HEAD = struct.Struct("<BIQ")


class FoxgloveClient:
    """Connects, collects advertised channels and the messages of its subscriptions."""

    def __init__(self, url: str):
        self.url = url
        self.server_info = None
        self.channels = {}  # topic -> advertised channel (dict as sent)
        self.messages = {}  # topic -> [(log_time, payload bytes)]
        self._topic_of_subscription = {}
        self._socket = None

    async def __aenter__(self):
        self._socket = await websockets.connect(self.url, subprotocols=SUBPROTOCOLS,
                                                max_size=None)
        return self

    async def __aexit__(self, *exc):
        await self._socket.close()

    async def _receive(self, timeout: float):
        frame = await asyncio.wait_for(self._socket.recv(), timeout)
        if isinstance(frame, bytes):
            opcode, subscription, log_time = _MESSAGE_HEAD.unpack_from(frame)
            if opcode == MESSAGE_DATA:
                topic = self._topic_of_subscription[subscription]
                self.messages.setdefault(topic, []).append(
                    (log_time, frame[_MESSAGE_HEAD.size:]))
            return
        operation = json.loads(frame)
        if operation["op"] == "serverInfo":
            self.server_info = operation
        elif operation["op"] == "advertise":
            for channel in operation["channels"]:
                self.channels[channel["topic"]] = channel

    async def wait_for_channels(self, topics, timeout: float):
        loop = asyncio.get_running_loop()
        deadline = loop.time() + timeout
        while not set(topics) <= set(self.channels):
            await self._receive(max(0.01, deadline - loop.time()))

    async def subscribe(self, topics):
        subscriptions = []
        for topic in topics:
            subscription = len(self._topic_of_subscription) + 1
            self._topic_of_subscription[subscription] = topic
            subscriptions.append({"id": subscription, "channelId": self.channels[topic]["id"]})
        await self._socket.send(json.dumps({"op": "subscribe", "subscriptions": subscriptions}))

    async def collect(self, until, timeout: float):
        """Receive until ``until(self)`` holds or ``timeout`` s have passed."""
        loop = asyncio.get_running_loop()
        deadline = loop.time() + timeout
        while not until(self) and loop.time() < deadline:
            try:
                await self._receive(max(0.01, deadline - loop.time()))
            except TimeoutError:
                break
