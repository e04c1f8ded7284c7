// exolink sweep report: the Pareto front of two chosen objectives and the parallel axes,
// drawn from the embedded designs. window.exolinkSweep exposes the shown front for tests.
(function () {
  "use strict";
  var S = JSON.parse(document.getElementById("exolink-data").textContent).sweep;
  var config = {responsive: true, displaylogo: false};
  var font = {family: "DejaVu Sans, Arial, sans-serif", size: 13};
  var api = {ready: false, front: [], pair: S.pareto.slice(), brushed: null};
  window.exolinkSweep = api;
  function unpack(text) {  // a column: little-endian float32, base64 (NaN: undefined)
    var raw = atob(text), bytes = new Uint8Array(raw.length);
    for (var k = 0; k < raw.length; k++) { bytes[k] = raw.charCodeAt(k); }
    return Array.from(new Float32Array(bytes.buffer));
  }
  S.parameters.forEach(function (p) {
    p.values = unpack(p.values);
    if (p.choices) { p.values = p.values.map(function (k) { return p.choices[k]; }); }
  });
  var objectives = {};
  S.objectives.forEach(function (o) { o.values = unpack(o.values); objectives[o.name] = o; });
  var n = S.keys.length;

  function fmt(v) { return typeof v === "number" ? String(+v.toPrecision(6)) : String(v); }
  var hover = S.keys.map(function (key, i) {
    return "design " + key + "<br>" + S.parameters.map(function (p) {
      return p.label + " = " + fmt(p.values[i]);
    }).join("<br>");
  });

  // The designs not dominated, x and y each minimized or maximized (sx, sy: +1 or -1, the
  // values compared as sx * x and sy * y, both then minimized): by best x (then y), each
  // kept when its y is better than every y kept before it.
  function paretoFront(x, y, members, sx, sy) {
    var order = members.slice().sort(function (i, j) {
      return sx * (x[i] - x[j]) || sy * (y[i] - y[j]);
    });
    var front = [], best = Infinity;
    order.forEach(function (i) { if (sy * y[i] < best) { front.push(i); best = sy * y[i]; } });
    return front;
  }
  function sense(o) { return o.maximized ? -1 : 1; }

  function points(idx, x, y, extra) {
    var trace = {x: idx.map(function (i) { return x[i]; }),
                 y: idx.map(function (i) { return y[i]; }),
                 text: idx.map(function (i) { return hover[i]; }),
                 hovertemplate: "%{text}<br>x = %{x:.6g}<br>y = %{y:.6g}<extra></extra>"};
    Object.keys(extra).forEach(function (k) { trace[k] = extra[k]; });
    return trace;
  }

  function drawPareto() {
    var a = objectives[api.pair[0]], b = objectives[api.pair[1]];
    var x = a.values, y = b.values, grey = [], feasible = [];
    for (var i = 0; i < n; i++) {
      if (isNaN(x[i]) || isNaN(y[i])) { continue; }
      (S.feasible[i] ? feasible : grey).push(i);
    }
    var front = paretoFront(x, y, feasible, sense(a), sense(b));
    api.front = front.map(function (i) { return [x[i], y[i], S.keys[i]]; });
    var traces = [
      points(grey, x, y, {type: "scattergl", mode: "markers", name: "not feasible",
                          marker: {color: "#b0b0b0", size: 5}}),
      points(feasible, x, y, {type: "scattergl", mode: "markers", name: "feasible",
                              marker: {color: "#1f77b4", size: 6, opacity: 0.8}}),
      points(front, x, y, {type: "scatter", mode: "lines+markers", name: "Pareto front",
                           line: {color: "#d62728", width: 2, shape: "hv"},
                           marker: {color: "#d62728", size: 8}})];
    var directions = [a, b].map(function (o) {
      return o.maximized ? "maximized" : "minimized"; });
    var layout = {title: {text: "Pareto front (x " + directions[0] + ", y " + directions[1] +
                                "; worst motion per design)"},
                  font: font, hovermode: "closest", height: 480,
                  xaxis: {title: {text: a.label}}, yaxis: {title: {text: b.label}},
                  legend: {x: 1.02, y: 1, xanchor: "left"},
                  margin: {l: 80, r: 20, t: 50, b: 60}};
    document.getElementById("pareto-count").textContent = feasible.length +
      " feasible and " + grey.length + " other designs drawn; " + front.length +
      " on the front";
    return Plotly.react("pareto", traces, layout, config);
  }

  function menu(id, k) {
    var select = document.getElementById(id);
    S.objectives.forEach(function (o) {
      var option = document.createElement("option");
      option.value = o.name;
      option.textContent = o.label;
      select.appendChild(option);
    });
    select.value = api.pair[k];
    select.addEventListener("change", function () {
      api.pair[k] = select.value;
      api.ready = false;
      drawPareto().then(function () { api.ready = true; });
    });
  }

  function drawParallel() {
    var members = S.lines;  // the feasible designs drawn (all, or a sample of the ranking)
    var params = {};
    S.parameters.forEach(function (p) { params[p.name] = p; });
    var dimensions = S.parallel.map(function (name) {
      var p = params[name], column = p || objectives[name];
      var dim = {label: column.label};
      if (p && p.choices) {
        dim.values = members.map(function (i) { return p.choices.indexOf(p.values[i]); });
        dim.tickvals = p.choices.map(function (c, k) { return k; });
        dim.ticktext = p.choices;
        dim.range = [0, Math.max(1, p.choices.length - 1)];
      } else {
        dim.values = members.map(function (i) { return column.values[i]; });
      }
      return dim;
    });
    var rank = objectives[S.rank].values;
    var trace = {type: "parcoords", dimensions: dimensions, labelangle: -12,
                 line: {color: members.map(function (i) { return rank[i]; }),
                        colorscale: "Viridis", showscale: true,
                        reversescale: !!objectives[S.rank].maximized,  // dark: the best
                        colorbar: {title: {text: objectives[S.rank].label}}}};
    var layout = {font: font, height: 480, margin: {l: 90, r: 90, t: 100, b: 30}};
    var count = document.getElementById("parallel-count");
    function brushed() {  // the feasible designs within every brushed range
      var dims = document.getElementById("parallel").data[0].dimensions;
      var kept = 0;
      members.forEach(function (_, m) {
        var inside = dims.every(function (d) {
          var c = d.constraintrange;
          if (!c || !c.length) { return true; }
          var ranges = Array.isArray(c[0]) ? c : [c];
          return ranges.some(function (r) {
            return d.values[m] >= r[0] && d.values[m] <= r[1];
          });
        });
        if (inside) { kept += 1; }
      });
      api.brushed = kept;
      count.textContent = kept + " of " + members.length +
        " drawn designs within the brushed ranges.";
    }
    return Plotly.newPlot("parallel", [trace], layout, config).then(function (gd) {
      brushed();
      gd.on("plotly_restyle", brushed);
    });
  }

  menu("pareto-x", 0);
  menu("pareto-y", 1);
  Promise.all([drawPareto(), drawParallel()]).then(function () { api.ready = true; });
})();
