// The tools, in the order of the Tools menu and the toolbar. A new tool is a file of its own
// under tools/ that defines its ToolInfo function (pencil.cpp: ToolInfo pencilTool()), and one
// line in this list.
#include "edittool.h"

#define VOXSMITH_TOOLS(X) \
    X(selectTool)         \
    X(pencilTool)         \
    X(eraseTool)          \
    X(paintTool)          \
    X(boxTool)            \
    X(shapeTool)          \
    X(extrudeTool)        \
    X(fillTool)           \
    X(eyedropperTool)

namespace voxsmith {

#define VOXSMITH_DECLARE_TOOL(f) ToolInfo f();
VOXSMITH_TOOLS(VOXSMITH_DECLARE_TOOL)

const std::vector<ToolInfo> &toolRegistry()
{
#define VOXSMITH_LIST_TOOL(f) f(),
    static const std::vector<ToolInfo> tools = {VOXSMITH_TOOLS(VOXSMITH_LIST_TOOL)};
    return tools;
}

} // namespace voxsmith
