/**
 * The three remote-site camera displays: one <img class="camera" data-topic=...> per
 * sensor_msgs/CompressedImage topic, its src replaced by each frame as a data: URL (rosbridge JSON
 * carries the uint8[] data base64-encoded). Subscribed with a throttle and queue_length 1, so a slow
 * page gets the newest frame instead of a backlog.
 */
import { state, setText } from './state.js';

export function setupCameras(container, topics, bridge, throttleMs) {
  const shown = {};
  topics.forEach((topic, i) => {
    const fig = document.createElement('figure');
    const img = document.createElement('img');
    img.className = 'camera';
    img.dataset.topic = topic;
    img.alt = `camera ${i + 1} (${topic})`;
    const cap = document.createElement('figcaption');
    const name = document.createElement('span');
    name.textContent = topic;
    const rate = document.createElement('span');
    rate.id = `camera-rate-${i}`;
    rate.textContent = 'no frames yet';
    cap.append(name, rate);
    fig.append(img, cap);
    container.append(fig);
    state.frames[topic] = 0;
    shown[topic] = 0;
    bridge.subscribe(topic, 'sensor_msgs/CompressedImage', { throttle_rate: throttleMs, queue_length: 1 }, (msg) => {
      const format = String(msg.format || '').toLowerCase();
      const mime = format.includes('png') ? 'image/png' : 'image/jpeg';
      if (typeof msg.data !== 'string' || !msg.data) return;
      img.src = `data:${mime};base64,${msg.data}`;
      state.frames[topic] += 1;
    });
  });
  // Frame rate per display, once a second.
  setInterval(() => {
    topics.forEach((topic, i) => {
      const n = state.frames[topic] - shown[topic];
      shown[topic] = state.frames[topic];
      if (state.frames[topic] > 0) setText(`camera-rate-${i}`, n > 0 ? `${n} fps` : 'no new frames');
    });
  }, 1000);
}
