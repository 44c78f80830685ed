// The web assets of handarm-run view, built into the program (runtime/CMakeLists.txt embeds the files):
// the page's template, script and style (runtime/handarm/view/web) and three.js r111 with the examples the
// page uses, from Debian's libjs-three.
#pragma once

namespace handarm::runtime {

extern const char* const kViewHtml;
extern const char* const kViewJs;
extern const char* const kViewCss;
extern const char* const kThreeJs;
extern const char* const kOrbitControlsJs;
extern const char* const kStlLoaderJs;
extern const char* const kColladaLoaderJs;
extern const char* const kObjLoaderJs;

}  // namespace handarm::runtime
