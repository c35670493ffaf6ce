// Measures a built page once MathJax has typeset it (tests/test_docs_browser.py): its height, the
// tables and code blocks wider than the content column, table cells holding raw JSON, images shown
// below their size, and its headings; the result is appended to the page as a pre element (id page-measure).
(function () {
  function report() {
    const article = document.querySelector("article") || document.body;
    const style = getComputedStyle(article);
    const column = article.clientWidth - parseFloat(style.paddingLeft) - parseFloat(style.paddingRight);
    const where = (el) => {
      const sec = el.closest("section");
      return (sec && sec.id) || "";
    };
    const out = {height: document.documentElement.scrollHeight, column: column, wide_tables: [], wide_code: [],
                 json_cells: [], small_images: [], broken_words: 0};
    article.querySelectorAll("table").forEach((t) => {
      const w = t.getBoundingClientRect().width;
      if (w > column + 1) out.wide_tables.push([where(t), Math.round(w)]);
    });
    article.querySelectorAll("pre").forEach((p) => {
      if (p.closest("details:not([open])")) return;
      if (p.scrollWidth > p.clientWidth + 1) out.wide_code.push([where(p), p.scrollWidth, p.clientWidth]);
    });
    article.querySelectorAll("td").forEach((td) => {
      const texts = [td.textContent].concat(Array.from(td.querySelectorAll("pre")).map((p) => p.textContent));
      for (const raw of texts) {
        const text = raw.trim();
        if (!/^[\[{]/.test(text)) continue;
        try { JSON.parse(text); out.json_cells.push([where(td), text.slice(0, 60)]); break; } catch (e) {}
      }
    });
    article.querySelectorAll("img").forEach((img) => {
      const shown = img.getBoundingClientRect().width;
      if (img.naturalWidth && shown / img.naturalWidth < 0.8)
        out.small_images.push([img.getAttribute("src"), Math.round(100 * shown / img.naturalWidth)]);
    });
    out.headings = Array.from(article.querySelectorAll("h1, h2, h3, h4, h5, h6")).map((h) => h.textContent.trim());
    out.sections = Array.from(article.querySelectorAll("section > section")).map((x) => [x.id, Math.round(x.getBoundingClientRect().height)]);
    const pre = document.createElement("pre");
    pre.id = "page-measure";
    pre.textContent = JSON.stringify(out);
    document.body.appendChild(pre);
  }
  function start() {
    const mj = window.MathJax && window.MathJax.startup && window.MathJax.startup.promise;
    (mj ? mj.then(report) : Promise.resolve().then(report));
  }
  if (document.readyState === "complete") start(); else window.addEventListener("load", start);
})();
