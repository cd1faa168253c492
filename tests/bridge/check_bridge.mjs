// Checks fivebar-bridge with Foxglove's own libraries: one FoxgloveClient (on `ws`) per
// subprotocol name, each sees the advertised channels, parses every schema and subscribes to
// fivebar/joint_state; every message is decoded from the advertised IDL with
// @foxglove/omgidl-serialization. With --slow, one more client subscribes and never reads. Each
// --call SERVICE=JSON is a service call of the first client, in turn, after the S seconds.
// Usage: node check_bridge.mjs --url ws://127.0.0.1:PORT --seconds S --out FILE [--slow]
//        [--call fivebar/plan={"goal":[0.05,0.3]} ...]
// Prints "subscribed" once every client is subscribed, then after S seconds (and the calls) one
// JSON summary line; FILE gets one JSON line per decoded joint state. Exit status 1 on any
// protocol fault.
import fs from "node:fs";
import { parseArgs } from "node:util";

import { parseIDL } from "@foxglove/omgidl-parser";
import { MessageReader } from "@foxglove/omgidl-serialization";
import wsProtocol from "@foxglove/ws-protocol";
import WebSocket from "ws";

const { FoxgloveClient } = wsProtocol;  // a CommonJS package
const { values: args } = parseArgs({
  options: {
    url: { type: "string" },
    seconds: { type: "string", default: "2" },
    out: { type: "string" },
    slow: { type: "boolean", default: false },
    call: { type: "string", multiple: true, default: [] },
  },
});
const CALL_TIMEOUT_MS = 30000;
const SUBPROTOCOLS = ["foxglove.websocket.v1", "foxglove.sdk.v1"];
const JOINT_STATE = "fivebar/joint_state";
const out = fs.createWriteStream(args.out);
const faults = [];

function fail(what) {
  faults.push(what);
  console.error(what);
}

/// A reader per channel, built from what the server advertised.
function readerOf(channel) {
  if (channel.encoding === "json") {
    JSON.parse(channel.schema);
    return { readMessage: (data) => JSON.parse(new TextDecoder().decode(data)) };
  }
  if (channel.encoding !== "cdr" || channel.schemaEncoding !== "omgidl") {
    throw new Error(`${channel.topic}: encoding ${channel.encoding}/${channel.schemaEncoding}`);
  }
  return new MessageReader(channel.schemaName, parseIDL(channel.schema));
}

/// One FoxgloveClient on one subprotocol; resolves once it is subscribed.
function connect(subprotocol, topics) {
  return new Promise((resolve, reject) => {
    const ws = new WebSocket(args.url, [subprotocol]);
    const client = new FoxgloveClient({ ws });
    const state = { subprotocol, channels: new Map(), count: 0, gaps: 0, last: {}, client, ws };
    client.on("error", (error) => reject(new Error(`${subprotocol}: ${error.message ?? error}`)));
    client.on("open", () => {
      if (ws.protocol !== subprotocol) fail(`${subprotocol}: server chose '${ws.protocol}'`);
    });
    client.on("serverInfo", (info) => (state.serverInfo = info));
    client.on("advertiseServices", (services) => {
      state.services = [...(state.services ?? []), ...services];
    });
    client.on("status", (status) => fail(`${subprotocol}: status ${JSON.stringify(status)}`));
    client.on("advertise", (channels) => {
      state.advertised = channels.map((c) => ({ id: c.id, topic: c.topic, encoding: c.encoding,
                                                schemaName: c.schemaName }));
      const subscriptions = new Map();
      for (const channel of channels) {
        try {
          const reader = readerOf(channel);
          if (topics.includes(channel.topic)) {
            subscriptions.set(client.subscribe(channel.id), { channel, reader });
          }
        } catch (error) {
          fail(`${channel.topic}: schema not usable: ${error.message}`);
        }
      }
      state.subscriptions = subscriptions;
      resolve(state);
    });
    client.on("message", ({ subscriptionId, timestamp, data }) => {
      const subscription = state.subscriptions.get(subscriptionId);
      if (!subscription) return fail(`${subprotocol}: message of unknown subscription`);
      const topic = subscription.channel.topic;
      const message = subscription.reader.readMessage(
        new Uint8Array(data.buffer, data.byteOffset, data.byteLength));
      if (topic === JOINT_STATE) {
        const previous = state.last[topic];
        if (previous !== undefined && message.sequence_number !== previous.sequence_number + 1n) {
          ++state.gaps;
        }
        ++state.count;
        out.write(JSON.stringify({
          subprotocol,
          timestamp: timestamp.toString(),
          sequence_number: message.sequence_number.toString(),
          robot_id: message.robot_id,
          position: Array.from(message.position),
          velocity: Array.from(message.velocity),
          desired_position: Array.from(message.desired_position),
        }) + "\n");
      }
      state.last[topic] = message;
    });
  });
}

/// The service calls of --call by `state`'s client, one after the other: per call its service,
/// request and either the response (ok) or the failure's message.
async function callServices(state) {
  const results = [];
  let callId = 0;
  for (const call of args.call) {
    const [service, request] = [call.slice(0, call.indexOf("=")), call.slice(call.indexOf("=") + 1)];
    const advertised = (state.services ?? []).find((s) => s.name === service);
    if (!advertised) {
      fail(`--call: service ${service} not advertised`);
      continue;
    }
    const id = ++callId;
    const answer = new Promise((resolve) => {
      const timer = setTimeout(() => resolve({ ok: false, message: "no answer" }), CALL_TIMEOUT_MS);
      const done = (result) => {
        clearTimeout(timer);
        state.client.off("serviceCallResponse", onResponse);
        state.client.off("serviceCallFailure", onFailure);
        resolve(result);
      };
      const onResponse = (response) => {
        if (response.callId !== id) return;
        const text = new TextDecoder().decode(response.data);
        done({ ok: true, response: JSON.parse(text) });
      };
      const onFailure = (failure) => {
        if (failure.callId === id) done({ ok: false, message: failure.message });
      };
      state.client.on("serviceCallResponse", onResponse);
      state.client.on("serviceCallFailure", onFailure);
    });
    state.client.sendServiceCallRequest({ serviceId: advertised.id, callId: id, encoding: "json",
                                          data: new DataView(new TextEncoder().encode(request).buffer) });
    results.push({ service, request, ...(await answer) });
  }
  return results;
}

/// A client that subscribes to the joint states and the drawing, then never reads its socket.
function connectSlow() {
  return new Promise((resolve, reject) => {
    const ws = new WebSocket(args.url, [SUBPROTOCOLS[1]]);
    ws.on("error", reject);
    ws.on("message", (data, binary) => {
      if (binary) return;
      const message = JSON.parse(data.toString());
      if (message.op !== "advertise") return;
      // The heavy channels, to fill its queue soon.
      const heavy = [JOINT_STATE, "fivebar/joint_state_monitor", "fivebar/bridge/robot_2d",
                     "fivebar/bridge/tracking_error"];
      const subscriptions = message.channels.filter((c) => heavy.includes(c.topic))
                                            .map((c, i) => ({ id: i, channelId: c.id }));
      ws.send(JSON.stringify({ op: "subscribe", subscriptions }));
      ws.pause();  // stops reading the socket (ws keeps it paused)
      resolve(ws);
    });
  });
}

try {
  const clients = await Promise.all([
    connect(SUBPROTOCOLS[0], [JOINT_STATE, "fivebar/bridge/robot_2d", "fivebar/bridge/status",
                              "fivebar/bridge/tracking_error", "fivebar/bridge/service_health"]),
    connect(SUBPROTOCOLS[1], [JOINT_STATE]),
  ]);
  const slow = args.slow ? await connectSlow() : null;
  console.log("subscribed");
  await new Promise((r) => setTimeout(r, Number(args.seconds) * 1000));
  const calls = await callServices(clients[0]);
  const summary = {
    faults,
    calls,
    clients: clients.map((c) => ({
      subprotocol: c.subprotocol,
      serverInfo: c.serverInfo,
      advertised: c.advertised,
      joint_states: c.count,
      gaps: c.gaps,
    })),
    robot_2d: clients[0].last["fivebar/bridge/robot_2d"] ?? null,
    tracking_error: clients[0].last["fivebar/bridge/tracking_error"] ?? null,
    service_health: clients[0].last["fivebar/bridge/service_health"] ?? null,
    status: clients[0].last["fivebar/bridge/status"] ?? null,
  };
  for (const c of clients) c.client.close();
  if (slow) slow.terminate();
  await new Promise((r) => out.end(r));
  console.log(JSON.stringify(summary, (key, value) => (typeof value === "bigint" ? value.toString() : value)));
  process.exit(faults.length === 0 ? 0 : 1);
} catch (error) {
  console.error(`check_bridge: ${error.stack ?? error}`);
  process.exit(1);
}
