/**
 * The connection to the project's rosbridge endpoint (roslibjs 1.x, the global ROSLIB from
 * /vendor/roslib/roslib.min.js). Subscriptions and publishers are declared once; on every
 * (re)connection they are re-created on a fresh ROSLIB.Ros, so a dropped bridge is survived by
 * reconnecting with a growing delay (1 s .. 8 s). A refused subscribe/advertise (bridge allow-list,
 * unknown type) is reported: as an error, or as a warning for optional (sim-only) topics.
 */
import { state, reportError, reportWarning, guard } from './state.js';

const RETRY_MIN_MS = 1000;
const RETRY_MAX_MS = 8000;

export class Bridge {
  constructor(url) {
    this.url = url;
    this.ros = null;
    this.subs = [];            // {name, type, opts, cb, topic}
    this.pubs = new Map();     // name -> {type, latch, topic}
    this.handlers = { connection: [], close: [], status: [] };
    this.statusText = 'connecting';
    this.retryMs = RETRY_MIN_MS;
    this.retryTimer = null;
    this.attempts = 0;
  }

  on(event, fn) { this.handlers[event].push(guard(`bridge ${event} handler`, fn)); }

  start() { this._connect(); }

  /** Subscribe for the page's lifetime. opts: throttle_rate (ms), queue_length, optional. */
  subscribe(name, type, opts, cb) {
    const sub = { name, type, opts: opts || {}, cb: guard(`message on ${name}`, cb), topic: null };
    this.subs.push(sub);
    if (state.connected) this._attachSub(this.ros, sub);
  }

  /** Publish msg on name (advertised on first use per connection). False when not connected. */
  publish(name, type, msg, latch = false) {
    let pub = this.pubs.get(name);
    if (!pub) {
      pub = { type, latch, topic: null };
      this.pubs.set(name, pub);
    }
    if (!state.connected || !this.ros) return false;
    if (!pub.topic) {
      pub.topic = new ROSLIB.Topic({ ros: this.ros, name, messageType: type, latch, queue_size: 10 });
      pub.topic.advertise();
      this.ros.once(`status:${pub.topic.advertiseId}`, guard('advertise status', (m) => {
        if (m.level === 'error') reportError(`advertise ${name}`, m.msg);
      }));
    }
    pub.topic.publish(msg);
    return true;
  }

  /** Value of a ROS parameter through rosapi (null when unset or unreadable). A failed call (the
   * bridge answers result false, e.g. a master query error) is retried up to `retries` times. */
  async getParam(name, retries = 4) {
    for (let attempt = 0; attempt <= retries; attempt++) {
      if (!state.connected) return null;
      const r = await this._getParamOnce(name);
      if (r.ok) return r.value;
      if (attempt === retries) reportWarning(`get_param ${name}`, r.error);
      else await new Promise((res) => setTimeout(res, 1000));
    }
    return null;
  }

  _getParamOnce(name) {
    return new Promise((resolve) => {
      const srv = new ROSLIB.Service({ ros: this.ros, name: '/rosapi/get_param', serviceType: 'rosapi/GetParam' });
      srv.callService({ name, default: '' }, guard('get_param reply', (res) => {
        let value;
        try { value = res.value ? JSON.parse(res.value) : null; } catch { value = null; }
        resolve({ ok: true, value });
      }), (err) => resolve({ ok: false, error: err }));
    });
  }

  _connect() {
    this.retryTimer = null;
    this.attempts += 1;
    // A fresh Ros per attempt (its topics' own re-send-on-reconnect never fires: it never reopens;
    // roslib 1.4.1's reconnect_on_close: false is broken, it calls callOnConnection unbound).
    const ros = new ROSLIB.Ros({});
    this.ros = ros;
    this._showStatus('connecting');
    ros.on('connection', guard('bridge connection', () => {
      if (ros !== this.ros) return;
      this.retryMs = RETRY_MIN_MS;
      state.connected = true;
      this._showStatus('connected');
      for (const sub of this.subs) this._attachSub(ros, sub);
      for (const fn of this.handlers.connection) fn();
    }));
    ros.on('close', guard('bridge close', () => {
      if (ros !== this.ros) return;
      const was = state.connected;
      state.connected = false;
      for (const sub of this.subs) sub.topic = null;
      for (const pub of this.pubs.values()) pub.topic = null;
      if (was) reportWarning('bridge', `connection to ${this.url} closed; reconnecting`);
      for (const fn of this.handlers.close) fn();
      this._scheduleRetry();
    }));
    ros.on('error', () => { /* always followed by 'close', which retries */ });
    ros.on('status', guard('bridge status', (m) => {
      if (m.level === 'error') reportError('bridge', m.msg);
      else reportWarning('bridge', m.msg);
    }));
    // Refused publishes answer with status:publish:<topic>:<n>, an event nobody waits for.
    ros.onAny(guard('bridge status', (event, m) => {
      if (typeof event === 'string' && event.startsWith('status:publish:') && m && m.level === 'error') {
        reportError(`publish ${event.split(':')[2]}`, m.msg);
      }
    }));
    try {
      ros.connect(this.url);
    } catch (e) {
      reportError(`connect ${this.url}`, e);
      this._scheduleRetry();
    }
  }

  _scheduleRetry() {
    if (this.retryTimer) return;
    const delay = this.retryMs;
    this.retryMs = Math.min(RETRY_MAX_MS, this.retryMs * 2);
    this._showStatus(`disconnected, retrying in ${(delay / 1000).toFixed(0)} s`);
    this.retryTimer = setTimeout(guard('bridge reconnect', () => this._connect()), delay);
  }

  _attachSub(ros, sub) {
    const topic = new ROSLIB.Topic({
      ros, name: sub.name, messageType: sub.type,
      throttle_rate: sub.opts.throttle_rate || 0, queue_length: sub.opts.queue_length || 0,
    });
    topic.subscribe(sub.cb);
    sub.topic = topic;
    ros.once(`status:${topic.subscribeId}`, guard('subscribe status', (m) => {
      if (m.level !== 'error') return;
      if (sub.opts.optional) reportWarning(`subscribe ${sub.name} (optional)`, m.msg);
      else reportError(`subscribe ${sub.name}`, m.msg);
    }));
  }

  /** The connection state text ('connected', 'disconnected, retrying in 2 s', ...) to the 'status'
   * handlers (main.js combines it with the robot side's liveness in the connection pill). */
  _showStatus(text) {
    this.statusText = text;
    for (const fn of this.handlers.status) fn(text);
  }
}
