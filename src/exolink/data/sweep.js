// exolink sweep report: the Pareto plot of two chosen columns and the parallel axes, drawn
// from the embedded designs; the front of a pair of objectives is embedded (computed by
// the functions that draw pareto.png). window.exolinkSweep exposes what is shown for tests.
(function () {
  "use strict";
  var S = JSON.parse(document.getElementById("exolink-data").textContent).sweep;
  var config = {responsive: true, displaylogo: false};
  var font = {family: "DejaVu Sans, Arial, sans-serif", size: 13};
  var api = {ready: false, front: [], steps: [[], []], pair: S.pareto.slice(),
             brushed: null};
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

  // The embedded front of the pair (x, y), or null: a column that is not an objective has
  // no direction, and a front needs one on both axes.
  function frontOf(x, y) {
    for (var k = 0; k < S.fronts.length; k++) {
      if (S.fronts[k].x === x && S.fronts[k].y === y) { return S.fronts[k]; }
    }
    return null;
  }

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
    var found = frontOf(a.name, b.name), front = found ? found.designs : [];
    var steps = found ? found.steps : [[], []], at = found ? found.points : [[], []];
    api.front = front.map(function (i, k) { return [at[0][k], at[1][k], S.keys[i]]; });
    api.steps = steps;
    var traces = [
      points(grey, x, y, {type: "scattergl", mode: "markers", name: "not feasible",
                          marker: {color: "#b0b0b0", size: 5}}),
      points(feasible, x, y, {type: "scattergl", mode: "markers", name: "feasible",
                              marker: {color: "#1f77b4", size: 6, opacity: 0.8}}),
      {type: "scatter", mode: "lines", name: "Pareto front", x: steps[0], y: steps[1],
       line: {color: "#d62728", width: 2}, hoverinfo: "skip"},
      {type: "scatter", mode: "markers", name: "on the front", showlegend: false,
       x: at[0], y: at[1], text: front.map(function (i) { return hover[i]; }),
       hovertemplate: "%{text}<br>x = %{x:.6g}<br>y = %{y:.6g}<extra></extra>",
       marker: {color: "#d62728", size: 8}}];
    var directions = [a, b].map(function (o) {
      return o.direction || "not an objective"; });
    var layout = {title: {text: (found ? "Pareto front" : "Designs, no front") + " (x " +
                                directions[0] + ", y " + directions[1] +
                                "; worst motion per design)"},
                  font: font, hovermode: "closest", height: 480,
                  xaxis: {title: {text: a.label}}, yaxis: {title: {text: b.label}},
                  legend: {x: 1.02, y: 1, xanchor: "left"},
                  margin: {l: 80, r: 20, t: 50, b: 60}};
    var none = [a, b].filter(function (o) { return !o.direction; })
      .map(function (o) { return o.name; });
    document.getElementById("pareto-count").textContent = feasible.length +
      " feasible and " + grey.length + " other designs drawn; " + (found ? front.length +
      " on the front" : "no front: " + none.join(" and ") + " not an objective of the " +
      "spec (no direction)");
    return Plotly.react("pareto", traces, layout, config);
  }

  function menu(id, k) {  // the objectives (with their directions), then the others
    var select = document.getElementById(id), groups = {};
    [["objectives", true], ["other columns (no direction)", false]].forEach(function (g) {
      groups[g[1]] = document.createElement("optgroup");
      groups[g[1]].label = g[0];
    });
    S.objectives.forEach(function (o) {
      var option = document.createElement("option");
      option.value = o.name;
      option.textContent = o.label;
      groups[!!o.direction].appendChild(option);
    });
    [true, false].forEach(function (g) {
      if (groups[g].children.length) { select.appendChild(groups[g]); }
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
                        // dark: the best
                        reversescale: objectives[S.rank].direction === "maximized",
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
