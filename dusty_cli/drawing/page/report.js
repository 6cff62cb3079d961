/* dusty report: the page's players. Reads the run from the JSON in #dusty-data; computes nothing
   of the training: every value shown is one the run recorded. No network, no library. */
(function () {
  "use strict";
  var data = JSON.parse(document.getElementById("dusty-data").textContent);
  var NS = "http://www.w3.org/2000/svg";
  function $(id) { return document.getElementById(id); }
  function fixed(v) { return v.toFixed(4); }
  function clear(node) { while (node.firstChild) { node.removeChild(node.firstChild); } }
  function el(tag, text, cls) {
    var node = document.createElement(tag);
    if (text !== undefined && text !== null) { node.textContent = text; }
    if (cls) { node.className = cls; }
    return node;
  }

  if ("big" in data) { if (data.big) { drawBig(data.big); } return; }
  var rooms = data.rooms;
  var n = rooms.length;

  // Without a drawing (too many rooms to lay out, no positions) the players still run, with no robot.
  var svg = document.querySelector("#drawing svg") || document.createElementNS(NS, "svg");
  var out = [];
  for (var r = 0; r < n; r++) { out.push([]); }
  data.source.forEach(function (s, m) { out[s].push(m); });
  var roomEls = {};
  svg.querySelectorAll("g.room").forEach(function (g) { roomEls[g.getAttribute("data-room")] = g; });
  var moveEls = Array.prototype.slice.call(svg.querySelectorAll("g.move"));
  var doorEls = Array.prototype.slice.call(svg.querySelectorAll(".door"));
  var index = {};
  rooms.forEach(function (name, i) { index[name] = i; });

  // ---------------------------------------------------------------- hover: a room's values per door
  var info = $("room-info");
  var selected = -1;
  function describe(i) {
    clear(info);
    var head = el("div");
    head.appendChild(el("b", rooms[i]));
    head.appendChild(document.createTextNode(data.dusty[i] ? " (dusty)" : ""));
    info.appendChild(head);
    if (!out[i].length) { info.appendChild(el("div", "no door")); return; }
    var list = el("ul");
    var top = Math.max.apply(null, out[i].map(function (m) { return data.norm[m]; }));
    out[i].forEach(function (m) {
      var item = el("li", "→ " + rooms[data.target[m]] + ": " + fixed(data.norm[m]) + "  (exact " + fixed(data.exact[m]) + ")");
      if (data.norm[m] === top && top > 0) { item.style.fontWeight = "bold"; }
      list.appendChild(item);
    });
    info.appendChild(list);
  }
  function routeText(i) {
    var route = data.routes[i];
    var words = route.map(function (room) { return rooms[room]; }).join(" → ");
    var moves = route.length - 1;
    var tour = data.outcomes[i] === "clean" || data.outcomes[i] === "already clean";
    return "greedy " + (tour ? "tour" : "route") + " from " + rooms[i] + ": " + words + " (" + moves + (moves === 1 ? " move" : " moves") + ", " + data.outcomes[i] + ")";
  }

  // ---------------------------------------------------------------- click: highlight its greedy route
  function highlight(i) {
    selected = i;
    var drawing = $("drawing");
    drawing.classList.toggle("no-route", i < 0);
    Object.keys(roomEls).forEach(function (name) { roomEls[name].classList.remove("on-route", "selected"); });
    moveEls.concat(doorEls).forEach(function (node) { node.classList.remove("on-route"); });
    if (i < 0) { $("route-text").textContent = "Click a room to see its greedy route."; return; }
    var route = data.routes[i];
    route.forEach(function (room) { roomEls[rooms[room]].classList.add("on-route"); });
    roomEls[rooms[i]].classList.add("selected");
    for (var k = 0; k + 1 < route.length; k++) {
      var a = rooms[route[k]], b = rooms[route[k + 1]];
      moveEls.forEach(function (node) {
        if (node.getAttribute("data-from") === a && node.getAttribute("data-to") === b) { node.classList.add("on-route"); }
      });
      doorEls.forEach(function (node) {
        var f = node.getAttribute("data-from"), t = node.getAttribute("data-to");
        if ((f === a && t === b) || (f === b && t === a)) { node.classList.add("on-route"); }
      });
    }
    $("route-text").textContent = routeText(i);
  }
  Object.keys(roomEls).forEach(function (name) {
    var g = roomEls[name];
    g.addEventListener("mouseenter", function () { g.classList.add("hover"); describe(index[name]); });
    g.addEventListener("mouseleave", function () { g.classList.remove("hover"); });
    g.addEventListener("click", function () {
      var i = index[name];
      highlight(selected === i ? -1 : i);
      if (selected >= 0) { rollout.start(i); }
    });
  });

  // ---------------------------------------------------------------- the robot on the drawing
  var robot = document.createElementNS(NS, "circle");
  robot.setAttribute("id", "robot");
  robot.setAttribute("r", "9");
  robot.setAttribute("fill", "#ffb300");
  robot.setAttribute("stroke", "#1b1b1b");
  robot.setAttribute("stroke-width", "2");
  robot.setAttribute("visibility", "hidden");
  svg.appendChild(robot);
  function place(room) {
    robot.setAttribute("data-room", rooms[room]);
    if (!data.centers) { return; }
    var c = data.centers[room];
    robot.setAttribute("cx", c[0]);
    robot.setAttribute("cy", c[1]);
    robot.setAttribute("visibility", "visible");
  }

  // ---------------------------------------------------------------- a player: step, play, pause, slider, keys
  function Player(prefix, count, show) {
    var self = this, timer = null;
    var slider = $(prefix + "-slider"), play = $(prefix + "-play");
    self.at = 0;
    self.count = count;
    self.go = function (at) {
      self.at = Math.max(0, Math.min(self.count - 1, at));
      slider.value = String(self.at);
      show(self.at);
    };
    self.resize = function (count) { self.count = count; slider.max = String(Math.max(0, count - 1)); };
    self.pause = function () { if (timer !== null) { clearInterval(timer); timer = null; } play.textContent = "▶ play"; };
    self.play = function () {
      if (self.at >= self.count - 1) { self.go(0); }
      play.textContent = "⏸ pause";
      timer = setInterval(function () {
        if (self.at >= self.count - 1) { self.pause(); return; }
        self.go(self.at + 1);
      }, 700);
    };
    self.toggle = function () { if (timer === null) { self.play(); } else { self.pause(); } };
    self.resize(count);
    play.addEventListener("click", self.toggle);
    $(prefix + "-next").addEventListener("click", function () { self.pause(); self.go(self.at + 1); });
    $(prefix + "-back").addEventListener("click", function () { self.pause(); self.go(self.at - 1); });
    $(prefix + "-first").addEventListener("click", function () { self.pause(); self.go(0); });
    $(prefix + "-last").addEventListener("click", function () { self.pause(); self.go(self.count - 1); });
    slider.addEventListener("input", function () { self.pause(); self.go(parseInt(slider.value, 10)); });
    $(prefix).addEventListener("keydown", function (event) {
      if (event.target.tagName === "SELECT") { return; }
      var keys = { ArrowRight: 1, ArrowLeft: -1 };
      if (event.key === " " || event.key === "k") { self.toggle(); }
      else if (event.key in keys) { self.pause(); self.go(self.at + keys[event.key]); }
      else if (event.key === "Home") { self.pause(); self.go(0); }
      else if (event.key === "End") { self.pause(); self.go(self.count - 1); }
      else { return; }
      event.preventDefault();
    });
  }

  // ---------------------------------------------------------------- rollout: the greedy route from a room
  var choose = $("rollout-start");
  rooms.forEach(function (name, i) {
    var option = el("option", name);
    option.value = String(i);
    choose.appendChild(option);
  });
  var rolloutRoute = [data.start];
  var rollout = new Player("rollout", 1, function (at) {
    var room = rolloutRoute[at];
    place(room);
    var last = at === rolloutRoute.length - 1;
    var text = "step " + at + " of " + (rolloutRoute.length - 1) + ": in " + rooms[room];
    if (last) {
      var outcome = data.outcomes[rolloutRoute[0]];
      if (outcome === "dust" || outcome === "already there") { text += " (dust: the robot is done)"; }
      else if (outcome === "clean" || outcome === "already clean") { text += " (every dusty room clean: the robot is done)"; }
      else { text += " (" + outcome + ")"; }
    }
    $("rollout-status").textContent = text;
    $("rollout-status").setAttribute("data-room", rooms[room]);
    $("rollout-status").setAttribute("data-done", last && data.dusty[room] ? "dust" : "");
  });
  rollout.start = function (i) {
    rollout.pause();
    choose.value = String(i);
    rolloutRoute = data.routes[i];
    rollout.resize(rolloutRoute.length);
    rollout.go(0);
  };
  choose.addEventListener("change", function () { rollout.start(parseInt(choose.value, 10)); });

  // ---------------------------------------------------------------- the episode player: the trace
  if (data.trace) {
    var steps = data.trace.steps;
    var cells = {};
    document.querySelectorAll("#episode-table td[data-move]").forEach(function (td) {
      cells[td.getAttribute("data-move")] = td;
    });
    var episodes = new Player("episodes", steps.length + 1, function (at) {
      var values = data.source.map(function () { return 0; });
      for (var j = 0; j < at; j++) { values[steps[j].move] = steps[j].value; }
      Object.keys(cells).forEach(function (m) {
        var td = cells[m];
        td.textContent = fixed(values[m]);
        td.setAttribute("data-value", String(values[m]));
        td.classList.remove("hit");
      });
      var status = $("episodes-status"), pre = $("episodes-update");
      markDoor(null, null);
      if (at === 0) {
        status.textContent = "before the first move: Q is 0 everywhere; episode 1 starts in " + rooms[data.trace.starts[0]];
        pre.textContent = "";
        place(data.trace.starts[0]);
        return;
      }
      var step = steps[at - 1];
      status.textContent = "move " + at + " of " + steps.length + " — " + step.head;
      pre.textContent = step.lines.join("\n");
      pre.setAttribute("data-value", String(step.value));
      var hit = cells[String(step.move)];
      if (hit) { hit.classList.add("hit"); }
      markDoor(rooms[data.source[step.taken]], rooms[data.target[step.taken]]);
      place(data.target[step.taken]);
      showRows(step);
    });
    function markDoor(a, b) {
      doorEls.forEach(function (node) {
        var f = node.getAttribute("data-from"), t = node.getAttribute("data-to");
        node.classList.toggle("on-step", a !== null && ((f === a && t === b) || (f === b && t === a)));
      });
    }
    function showRows(step) {
      var shown = {};
      shown[data.source[step.move]] = true;
      document.querySelectorAll("#episode-table tr[data-room]").forEach(function (tr) {
        if (tr.getAttribute("data-sparse") === "1") {
          tr.hidden = !shown[index[tr.getAttribute("data-room")]];
        }
      });
    }
    episodes.go(0);
  }

  // ---------------------------------------------------------------- start
  highlight(-1);
  rollout.start(data.start);
  $("drawing").addEventListener("mouseleave", function () { if (selected >= 0) { describe(selected); } });

  // ---------------------------------------------------------------- above the page's room limit: a canvas heat map
  function drawBig(big) {
    var canvas = $("big-drawing");
    var scale = Math.min(1, 2400 / big.width);
    canvas.width = Math.ceil(big.width * scale);
    canvas.height = Math.ceil(big.height * scale);
    var ctx = canvas.getContext("2d");
    ctx.fillStyle = "#ffffff";
    ctx.fillRect(0, 0, canvas.width, canvas.height);
    var boxes = big.boxes;
    for (var i = 0, k = 0; k < boxes.length; i++, k += 4) {
      ctx.fillStyle = big.palette[big.fills[i]];
      ctx.fillRect(boxes[k] * scale, boxes[k + 1] * scale, Math.max(1, boxes[k + 2] * scale), Math.max(1, boxes[k + 3] * scale));
    }
    ctx.strokeStyle = "#8d4a14";
    ctx.lineWidth = 2;
    big.dusty.forEach(function (room) {
      var k = room * 4;
      ctx.strokeRect(boxes[k] * scale, boxes[k + 1] * scale, Math.max(2, boxes[k + 2] * scale), Math.max(2, boxes[k + 3] * scale));
    });
    canvas.setAttribute("data-rooms", String(boxes.length / 4));
  }
})();
