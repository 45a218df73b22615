# SPDX-License-Identifier: LGPL-2.1-or-later
# th-serve's pages, scripts and styles: copied into build/tools/serve, where th-serve
# serves them from (installed: share/talkinghead/serve). Every file is listed here;
# nothing else is served.
th_serve_page_targets = []
foreach page : ['index.html', 'th-serve.js', 'th-serve.css',
    'turing.html', 'turing.js', 'turing.css']
  th_serve_page_targets += fs.copyfile(page, install : true, install_dir : th_serve_data_dir)
endforeach
