// A small client of the Foxglove WebSocket protocol v1 (foxglove/ws-protocol, docs/spec.md), as
// fivebar-bridge speaks it: JSON channels (subscribe, Message Data frames) and JSON services
// (Service Call Request / Response frames, serviceCallFailure).

const MESSAGE_DATA = 0x01;
const SERVICE_CALL_REQUEST = 0x02;
const SERVICE_CALL_RESPONSE = 0x03;

export class FoxgloveConnection {
  /// url: ws://HOST:PORT; handlers: {open(info), close(), status(message), message(topic, data,
  /// timestampNs)} where data is the parsed JSON and timestampNs a BigInt.
  constructor(url, topics, handlers) {
    this.topics = topics;
    this.handlers = handlers;
    this.subscriptions = new Map();  // subscription id -> topic
    this.services = new Map();       // name -> id
    this.calls = new Map();          // call id -> {resolve, reject}
    this.nextCallId = 1;
    this.decoder = new TextDecoder();
    this.encoder = new TextEncoder();
    this.ws = new WebSocket(url, ["foxglove.websocket.v1"]);
    this.ws.binaryType = "arraybuffer";
    this.ws.onmessage = (event) => this.receive(event.data);
    this.ws.onclose = () => {
      for (const call of this.calls.values()) call.reject(new Error("connection closed"));
      this.calls.clear();
      handlers.close();
    };
  }

  /// True once the server offers services (it is not read-only).
  get canAct() { return this.services.size > 0; }

  receive(data) {
    if (typeof data === "string") return this.receiveText(JSON.parse(data));
    const view = new DataView(data);
    const opcode = view.getUint8(0);
    if (opcode === MESSAGE_DATA) {
      const topic = this.subscriptions.get(view.getUint32(1, true));
      if (topic === undefined) return;
      const timestampNs = view.getBigUint64(5, true);
      const text = this.decoder.decode(new Uint8Array(data, 13));
      this.handlers.message(topic, JSON.parse(text), timestampNs);
    } else if (opcode === SERVICE_CALL_RESPONSE) {
      const callId = view.getUint32(5, true);
      const encodingLength = view.getUint32(9, true);
      const call = this.calls.get(callId);
      if (!call) return;
      this.calls.delete(callId);
      call.resolve(JSON.parse(this.decoder.decode(new Uint8Array(data, 13 + encodingLength))));
    }
  }

  receiveText(message) {
    switch (message.op) {
      case "serverInfo":
        this.info = message;
        break;
      case "advertise": {
        const wanted = message.channels.filter((c) => this.topics.includes(c.topic));
        const subscriptions = wanted.map((channel, i) => {
          this.subscriptions.set(i + 1, channel.topic);
          return { id: i + 1, channelId: channel.id };
        });
        this.ws.send(JSON.stringify({ op: "subscribe", subscriptions }));
        this.handlers.open(this.info);
        break;
      }
      case "advertiseServices":
        for (const service of message.services) this.services.set(service.name, service.id);
        this.handlers.open(this.info);
        break;
      case "serviceCallFailure": {
        const call = this.calls.get(message.callId);
        if (!call) return;
        this.calls.delete(message.callId);
        call.reject(new Error(message.message));
        break;
      }
      case "status":
        this.handlers.status(message.message);
        break;
    }
  }

  /// Calls a service with a JSON request; resolves to its JSON response, rejects with the reason
  /// of a serviceCallFailure.
  call(name, request) {
    const serviceId = this.services.get(name);
    if (serviceId === undefined) return Promise.reject(new Error(`no service ${name}`));
    const callId = this.nextCallId++;
    const encoding = this.encoder.encode("json");
    const payload = this.encoder.encode(JSON.stringify(request));
    const frame = new Uint8Array(13 + encoding.length + payload.length);
    const view = new DataView(frame.buffer);
    view.setUint8(0, SERVICE_CALL_REQUEST);
    view.setUint32(1, serviceId, true);
    view.setUint32(5, callId, true);
    view.setUint32(9, encoding.length, true);
    frame.set(encoding, 13);
    frame.set(payload, 13 + encoding.length);
    return new Promise((resolve, reject) => {
      this.calls.set(callId, { resolve, reject });
      this.ws.send(frame);
    });
  }
}
