// World <-> screen transform of the canvas: metres, y up, pan and zoom.

export class View {
  constructor() { this.scale = 20; this.tx = 0; this.ty = 0; this.width = 800; this.height = 600; }

  resize(width, height) { this.width = width; this.height = height; }

  fit([x0, y0, x1, y1], margin = 28) {
    const w = Math.max(x1 - x0, 1e-3), h = Math.max(y1 - y0, 1e-3);
    this.scale = Math.max(1e-3, Math.min((this.width - 2 * margin) / w, (this.height - 2 * margin) / h));
    this.tx = this.width / 2 - this.scale * (x0 + x1) / 2;
    this.ty = this.height / 2 + this.scale * (y0 + y1) / 2;
  }

  toScreen([x, y]) { return [this.tx + this.scale * x, this.ty - this.scale * y]; }

  toWorld([sx, sy]) { return [(sx - this.tx) / this.scale, (this.ty - sy) / this.scale]; }

  zoomAt([sx, sy], factor) {
    const [wx, wy] = this.toWorld([sx, sy]);
    this.scale = Math.min(2000, Math.max(0.5, this.scale * factor));
    this.tx = sx - this.scale * wx;
    this.ty = sy + this.scale * wy;
  }

  pan(dx, dy) { this.tx += dx; this.ty += dy; }

  matrix() { return `matrix(${this.scale} 0 0 ${-this.scale} ${this.tx} ${this.ty})`; }

  px(pixels) { return pixels / this.scale; } // a length of `pixels` on screen, in metres
}
